// `tandem model inspect FILE.urdf`: links, joints, dofs, limits, total mass and the named chains
// of a robot (from the chains file beside the URDF), or the input errors (exit 2) naming the file
// and the line or element.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>

#include "commands.hpp"
#include "tandem/robots/robot_model.hpp"

namespace tandem::cli {

namespace {

const char* type_name(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFixed:
      return "fixed";
  }
  return "?";
}

void inspect_model(const std::string& file) {
  const RobotModel model = load_robot_model(file);
  const std::filesystem::path chains_file = chains_path_for(file);
  std::printf("file: %s\n", file.c_str());
  std::printf("robot: %s\n", model.name().c_str());
  std::printf("chains_file: %s\n",
              std::filesystem::exists(chains_file) ? chains_file.string().c_str() : "none");
  std::printf("total_mass_kg: %.6g\n", model.total_mass_kg());
  std::printf("links: %d\n", model.num_links());
  for (const RobotLink& link : model.links()) {
    if (!link.parent.valid()) {
      std::printf("  %-24s root, mass %.6g kg\n", link.name.c_str(), link.mass_kg);
      continue;
    }
    std::printf("  %-24s parent %s via %s (%s), mass %.6g kg\n", link.name.c_str(),
                model.link(link.parent).name.c_str(), link.joint_name.c_str(),
                type_name(link.joint_type), link.mass_kg);
  }
  std::printf("dofs: %d\n", model.num_dofs());
  for (int k = 0; k < model.num_dofs(); ++k) {
    const RobotDof& dof = model.dofs()[static_cast<std::size_t>(k)];
    const bool revolute = dof.type == JointType::kRevolute;
    std::printf("  %2d %-20s %-9s", k, dof.joint_name.c_str(), type_name(dof.type));
    if (std::isfinite(dof.lower) && std::isfinite(dof.upper)) {
      std::printf(" limits [%.6g, %.6g] %s", dof.lower, dof.upper, revolute ? "rad" : "m");
      if (revolute) {
        std::printf(" ([%.2f, %.2f] deg)", dof.lower * 180.0 / std::numbers::pi,
                    dof.upper * 180.0 / std::numbers::pi);
      }
    } else {
      std::printf(" no limits");
    }
    std::printf(", velocity %.6g %s, effort %.6g %s\n", dof.velocity_limit,
                revolute ? "rad/s" : "m/s", dof.effort_limit, revolute ? "N m" : "N");
  }
  std::printf("chains: %d\n", static_cast<int>(model.chains().size()));
  for (const KinematicChain& chain : model.chains()) {
    std::printf("  %s: %s -> %s, %d dofs:", chain.name.c_str(),
                model.link(chain.root_link).name.c_str(), model.link(chain.tip_link).name.c_str(),
                chain.num_dofs());
    for (const DofIndex dof : chain.dofs) {
      std::printf(" %s", model.dof(dof).joint_name.c_str());
    }
    if (!chain.locked_dofs.empty()) {
      std::printf("; locked:");
      for (const DofIndex dof : chain.locked_dofs) {
        std::printf(" %s", model.dof(dof).joint_name.c_str());
      }
    }
    std::printf("\n");
  }
}

}  // namespace

void add_model_commands(CLI::App& app, int& exit_code) {
  (void)exit_code;  // inspecting is a plain success or bad input (InputError -> exit 2)
  CLI::App* model = app.add_subcommand("model", "Robot models (URDF + chains file)");
  model->require_subcommand(1);
  CLI::App* inspect = model->add_subcommand(
      "inspect", "Links, joints, dofs, limits, total mass and named chains of a URDF robot");
  auto file = std::make_shared<std::string>();
  inspect->add_option("FILE", *file, "URDF file; chains from FILE's <name>.chains.toml")
      ->required();
  inspect->callback([file] { inspect_model(*file); });
}

}  // namespace tandem::cli
