// The report viewer's JavaScript bundle (built from report/ by report/build.mjs), linked into
// the binary as read-only data so that `tandem report` needs no files beside it.
#ifndef TANDEM_REPORT_BUNDLE
#error "TANDEM_REPORT_BUNDLE must name the bundle file"
#endif

__asm__(
    ".section .rodata\n"
    ".global tandem_report_bundle_begin\n"
    "tandem_report_bundle_begin:\n"
    ".incbin \"" TANDEM_REPORT_BUNDLE
    "\"\n"
    ".global tandem_report_bundle_end\n"
    "tandem_report_bundle_end:\n"
    ".byte 0\n"
    ".previous\n");
