#include "tandem/robots/robot_model.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "tandem/core/check.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

class Fnv1a {
 public:
  void add_bytes(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 1099511628211ULL;
    }
  }
  void add(double value) { add_bytes(&value, sizeof value); }
  void add(int value) { add_bytes(&value, sizeof value); }
  void add(const std::string& text) {
    add_bytes(text.data(), text.size());
    add(static_cast<int>(text.size()));
  }
  template <typename Derived>
  void add(const Eigen::MatrixBase<Derived>& m) {
    for (Eigen::Index i = 0; i < m.size(); ++i) {
      add(m(i));
    }
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037ULL;
};

std::string where_of(const std::filesystem::path& file, const toml::source_region& region) {
  std::ostringstream out;
  out << file.string() << ':' << region.begin.line << ':' << region.begin.column;
  return out.str();
}

std::string type_name(const toml::node& node) {
  std::ostringstream out;
  out << node.type();
  return out.str();
}

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

std::string joined_names(const std::vector<KinematicChain>& chains) {
  std::string names;
  for (const KinematicChain& c : chains) {
    names += names.empty() ? "" : ", ";
    names += c.name;
  }
  return names.empty() ? std::string("none") : names;
}

}  // namespace

RobotModel::RobotModel(const UrdfModel& urdf, const std::vector<ChainSpec>& chains)
    : name_(urdf.name), source_(urdf.source) {
  const int num_links = static_cast<int>(urdf.links.size());
  if (num_links == 0) {
    throw InputError(source_.string() + ": robot '" + name_ + "' has no links");
  }
  links_.resize(static_cast<std::size_t>(num_links));
  for (int l = 0; l < num_links; ++l) {
    const UrdfLink& in = urdf.links[static_cast<std::size_t>(l)];
    RobotLink& out = links_[static_cast<std::size_t>(l)];
    out.name = in.name;
    out.mass_kg = in.mass_kg;
    out.p_LCom_L = in.X_LI.translation();
    const Eigen::Matrix3d R_LI = in.X_LI.rotation();
    out.inertia_Com_L = R_LI * in.inertia_I_kg_m2 * R_LI.transpose();
    total_mass_kg_ += in.mass_kg;
    if (l == 0) {
      continue;
    }
    const UrdfJoint& joint = urdf.joints[static_cast<std::size_t>(l - 1)];
    assert(joint.child_link == l && joint.parent_link < l);
    out.parent = LinkIndex(joint.parent_link);
    out.joint_name = joint.name;
    out.joint_type = joint.type;
    out.R_PJ = joint.X_PJ.rotation();
    out.p_PJ = joint.X_PJ.translation();
    out.R_PJ_is_identity = out.R_PJ == Eigen::Matrix3d::Identity();
    out.axis_L = joint.axis_J.normalized();
    for (int a = 0; a < 3; ++a) {
      if (std::abs(out.axis_L[a]) == 1.0) {
        out.axis_index = a;
        out.axis_sign = out.axis_L[a];
      }
    }
    if (joint.type != JointType::kFixed) {
      out.dof = DofIndex(static_cast<int>(dofs_.size()));
      RobotDof dof;
      dof.joint_name = joint.name;
      dof.type = joint.type;
      dof.link = LinkIndex(l);
      dof.lower = joint.has_limits ? joint.lower : -std::numeric_limits<double>::infinity();
      dof.upper = joint.has_limits ? joint.upper : std::numeric_limits<double>::infinity();
      dof.velocity_limit = joint.velocity;
      dof.effort_limit = joint.effort;
      dofs_.push_back(dof);
    }
  }
  lower_.resize(num_dofs());
  upper_.resize(num_dofs());
  for (int k = 0; k < num_dofs(); ++k) {
    lower_[k] = dofs_[static_cast<std::size_t>(k)].lower;
    upper_[k] = dofs_[static_cast<std::size_t>(k)].upper;
  }

  Fnv1a hash;
  hash.add(name_);
  for (const RobotLink& l : links_) {
    hash.add(l.name);
    hash.add(l.parent.value);
    hash.add(static_cast<int>(l.joint_type));
    hash.add(l.R_PJ);
    hash.add(l.p_PJ);
    hash.add(l.axis_L);
    hash.add(l.mass_kg);
    hash.add(l.p_LCom_L);
  }
  hash.add(lower_);
  hash.add(upper_);
  fingerprint_ = hash.value();

  for (const ChainSpec& spec : chains) {
    if (find_chain(spec.name) != nullptr) {
      fail(spec.where, "chain '" + spec.name + "' is declared twice");
    }
    chains_.push_back(make_chain(spec));
  }
}

const RobotLink& RobotModel::link(LinkIndex index) const {
  TANDEM_CHECK(index.valid() && index.value < num_links(), "link of this robot model");
  return links_[static_cast<std::size_t>(index.value)];
}

const RobotDof& RobotModel::dof(DofIndex index) const {
  TANDEM_CHECK(index.valid() && index.value < num_dofs(), "dof of this robot model");
  return dofs_[static_cast<std::size_t>(index.value)];
}

LinkIndex RobotModel::link_index(std::string_view link_name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == link_name) {
      return LinkIndex(static_cast<int>(i));
    }
  }
  return LinkIndex();
}

DofIndex RobotModel::dof_index(std::string_view joint_name) const {
  for (std::size_t i = 0; i < dofs_.size(); ++i) {
    if (dofs_[i].joint_name == joint_name) {
      return DofIndex(static_cast<int>(i));
    }
  }
  return DofIndex();
}

const KinematicChain* RobotModel::find_chain(std::string_view chain_name) const {
  for (const KinematicChain& c : chains_) {
    if (c.name == chain_name) {
      return &c;
    }
  }
  return nullptr;
}

const KinematicChain& RobotModel::chain(std::string_view chain_name) const {
  const KinematicChain* c = find_chain(chain_name);
  if (c == nullptr) {
    throw InputError(source_.string() + ": robot '" + name_ + "' has no chain '" +
                     std::string(chain_name) + "' (chains: " + joined_names(chains_) + ")");
  }
  return *c;
}

KinematicChain RobotModel::make_chain(const ChainSpec& spec) const {
  const std::string where = spec.where.empty() ? source_.string() : spec.where;
  const std::string what = "chain '" + spec.name + "': ";
  if (spec.name.empty()) {
    fail(where, "chain without a name");
  }
  KinematicChain chain;
  chain.name = spec.name;
  chain.root_link = link_index(spec.root);
  chain.tip_link = link_index(spec.tip);
  if (!chain.root_link.valid()) {
    fail(where, what + "root link '" + spec.root + "' is not a link of robot '" + name_ + "'");
  }
  if (!chain.tip_link.valid()) {
    fail(where, what + "tip link '" + spec.tip + "' is not a link of robot '" + name_ + "'");
  }
  // Ancestors of the tip, tip first.
  std::vector<LinkIndex> up;
  bool root_found = chain.root_link == chain.tip_link;
  for (LinkIndex l = chain.tip_link; l.value > 0; l = link(l).parent) {
    up.push_back(l);
  }
  std::vector<LinkIndex> chain_links;  // links strictly below the root, up to the tip, tip first
  for (const LinkIndex l : up) {
    if (l == chain.root_link) {
      root_found = true;
      break;
    }
    chain_links.push_back(l);
  }
  if (chain.root_link.value == 0) {
    root_found = true;
  }
  if (!root_found) {
    fail(where,
         what + "root link '" + spec.root + "' is not an ancestor of tip link '" + spec.tip + "'");
  }
  chain.path_links.assign(up.rbegin(), up.rend());
  for (const std::string& locked : spec.locked) {
    const DofIndex dof_of_joint = dof_index(locked);
    const bool on_path =
        dof_of_joint.valid() && std::find(chain_links.begin(), chain_links.end(),
                                          dof(dof_of_joint).link) != chain_links.end();
    if (!on_path) {
      fail(where, what + "locked joint '" + locked + "' is not a movable joint between '" +
                      spec.root + "' and '" + spec.tip + "'");
    }
    chain.locked_dofs.push_back(dof_of_joint);
  }
  for (auto it = chain_links.rbegin(); it != chain_links.rend(); ++it) {
    const DofIndex moved = link(*it).dof;
    if (!moved.valid() || std::find(chain.locked_dofs.begin(), chain.locked_dofs.end(), moved) !=
                              chain.locked_dofs.end()) {
      continue;
    }
    chain.dofs.push_back(moved);
    chain.dof_links.push_back(*it);
  }
  if (chain.dofs.empty()) {
    fail(where, what + "no movable joint between '" + spec.root + "' and '" + spec.tip + "'");
  }
  return chain;
}

Eigen::VectorXd RobotModel::neutral_configuration() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(num_dofs());
  return q.cwiseMax(lower_).cwiseMin(upper_);
}

std::filesystem::path chains_path_for(const std::filesystem::path& urdf_path) {
  std::filesystem::path path = urdf_path;
  path.replace_extension(".chains.toml");
  return path;
}

std::vector<ChainSpec> load_chain_specs(const std::filesystem::path& toml_path) {
  toml::table root;
  try {
    root = toml::parse_file(toml_path.string());
  } catch (const toml::parse_error& e) {
    fail(where_of(toml_path, e.source()), std::string(e.description()));
  }
  std::vector<ChainSpec> specs;
  for (const auto& [key, node] : root) {
    if (key.str() != "chain") {
      fail(where_of(toml_path, node.source()),
           "unknown key '" + std::string(key.str()) + "' (expected [[chain]] tables)");
    }
  }
  const toml::node* chains = root.get("chain");
  if (chains == nullptr) {
    return specs;
  }
  const toml::array* list = chains->as_array();
  if (list == nullptr) {
    fail(where_of(toml_path, chains->source()), "'chain' must be an array of tables [[chain]]");
  }
  for (const toml::node& item : *list) {
    const toml::table* table = item.as_table();
    if (table == nullptr) {
      fail(where_of(toml_path, item.source()), "'chain' must be an array of tables [[chain]]");
    }
    ChainSpec spec;
    spec.where = where_of(toml_path, table->source());
    auto text = [&](const char* key, std::string& out) {
      const toml::node* value = table->get(key);
      if (value == nullptr) {
        fail(spec.where, std::string("chain needs a string '") + key + "'");
      }
      if (!value->is_string()) {
        fail(where_of(toml_path, value->source()),
             std::string("'") + key + "' must be a string, got " + type_name(*value));
      }
      out = value->as_string()->get();
    };
    for (const auto& [key, value] : *table) {
      const std::string_view k = key.str();
      if (k != "name" && k != "root" && k != "tip" && k != "locked") {
        fail(where_of(toml_path, value.source()),
             "unknown chain key '" + std::string(k) + "' (expected name, root, tip, locked)");
      }
    }
    text("name", spec.name);
    text("root", spec.root);
    text("tip", spec.tip);
    if (const toml::node* locked = table->get("locked"); locked != nullptr) {
      const toml::array* names = locked->as_array();
      if (names == nullptr) {
        fail(where_of(toml_path, locked->source()), "'locked' must be an array of joint names");
      }
      for (const toml::node& n : *names) {
        if (!n.is_string()) {
          fail(where_of(toml_path, n.source()), "'locked' must be an array of joint names");
        }
        spec.locked.push_back(n.as_string()->get());
      }
    }
    specs.push_back(std::move(spec));
  }
  return specs;
}

RobotModel load_robot_model(const std::filesystem::path& urdf_path) {
  const UrdfModel urdf = load_urdf(urdf_path);
  const std::filesystem::path chains_path = chains_path_for(urdf_path);
  std::vector<ChainSpec> specs;
  if (std::filesystem::exists(chains_path)) {
    specs = load_chain_specs(chains_path);
  }
  return RobotModel(urdf, specs);
}

}  // namespace tandem
