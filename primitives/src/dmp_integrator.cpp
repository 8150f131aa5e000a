#include "tandem/primitives/dmp_integrator.hpp"

#include <cstring>
#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {

const char* integrator_name(DmpIntegrator integrator) {
  switch (integrator) {
    case DmpIntegrator::kSemiImplicitEuler:
      return "semi_implicit_euler";
    case DmpIntegrator::kRungeKutta4:
      return "rk4";
  }
  return "unknown";
}

DmpIntegrator parse_integrator(const char* name, const char* where) {
  if (std::strcmp(name, "semi_implicit_euler") == 0) return DmpIntegrator::kSemiImplicitEuler;
  if (std::strcmp(name, "rk4") == 0) return DmpIntegrator::kRungeKutta4;
  throw InputError(std::string(where) +
                   ": integrator must be 'semi_implicit_euler' or 'rk4', got '" + name + "'");
}

}  // namespace tandem
