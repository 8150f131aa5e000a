#include "tandem/engine/urdf_model.hpp"

#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

struct Place {
  int row = 0;
  int col = 0;
};

struct XmlLink {
  std::string name;
  Place place;
  Place mass_place;
  std::vector<std::pair<std::string, Place>> mesh_files;
};

struct XmlJoint {
  std::string name;
  std::string type;
  std::string parent;
  std::string child;
  Place place;
  Place parent_place;
  Place child_place;
};

class Reporter {
 public:
  explicit Reporter(const std::filesystem::path& source) : source_(source.string()) {}

  [[noreturn]] void fail(const Place& place, const std::string& what) const {
    std::ostringstream out;
    out << source_ << ':' << place.row << ':' << place.col << ": " << what;
    throw InputError(out.str());
  }

 private:
  std::string source_;
};

Place place_of(const TiXmlBase* node) { return {node->Row(), node->Column()}; }

std::string attribute(const TiXmlElement* element, const char* name) {
  const char* value = element->Attribute(name);
  return value != nullptr ? std::string(value) : std::string();
}

std::filesystem::path resolve_mesh(const std::string& file_name,
                                   const std::filesystem::path& source) {
  std::string name = file_name;
  constexpr std::string_view kFileScheme = "file://";
  if (name.rfind(kFileScheme, 0) == 0) {
    name = name.substr(kFileScheme.size());
  }
  std::filesystem::path path(name);
  if (path.is_relative()) {
    path = source.parent_path() / path;
  }
  return path.lexically_normal();
}

// Structure with element positions, read with tinyxml (urdfdom reports neither file nor line).
void read_structure(const TiXmlElement* robot, const Reporter& report, std::vector<XmlLink>& links,
                    std::vector<XmlJoint>& joints) {
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e != nullptr;
       e = e->NextSiblingElement("link")) {
    XmlLink link;
    link.name = attribute(e, "name");
    link.place = place_of(e);
    if (link.name.empty()) {
      report.fail(link.place, "<link> needs a non-empty 'name' attribute");
    }
    link.mass_place = link.place;
    if (const TiXmlElement* inertial = e->FirstChildElement("inertial")) {
      if (const TiXmlElement* mass = inertial->FirstChildElement("mass")) {
        link.mass_place = place_of(mass);
      } else {
        link.mass_place = place_of(inertial);
      }
    }
    for (const TiXmlElement* c = e->FirstChildElement("collision"); c != nullptr;
         c = c->NextSiblingElement("collision")) {
      const TiXmlElement* geometry = c->FirstChildElement("geometry");
      if (geometry == nullptr) {
        report.fail(place_of(c), "<collision> of link '" + link.name + "' has no <geometry>");
      }
      if (const TiXmlElement* mesh = geometry->FirstChildElement("mesh")) {
        link.mesh_files.emplace_back(attribute(mesh, "filename"), place_of(mesh));
      }
    }
    links.push_back(std::move(link));
  }
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint")) {
    XmlJoint joint;
    joint.name = attribute(e, "name");
    joint.type = attribute(e, "type");
    joint.place = place_of(e);
    if (joint.name.empty()) {
      report.fail(joint.place, "<joint> needs a non-empty 'name' attribute");
    }
    const TiXmlElement* parent = e->FirstChildElement("parent");
    const TiXmlElement* child = e->FirstChildElement("child");
    if (parent == nullptr || attribute(parent, "link").empty()) {
      report.fail(joint.place, "joint '" + joint.name + "' needs <parent link=\"...\"/>");
    }
    if (child == nullptr || attribute(child, "link").empty()) {
      report.fail(joint.place, "joint '" + joint.name + "' needs <child link=\"...\"/>");
    }
    joint.parent = attribute(parent, "link");
    joint.child = attribute(child, "link");
    joint.parent_place = place_of(parent);
    joint.child_place = place_of(child);
    joints.push_back(std::move(joint));
  }
}

// Checks names, joint types, references, the tree shape and mesh files. Returns the root link.
std::string check_structure(const std::vector<XmlLink>& links, const std::vector<XmlJoint>& joints,
                            const std::filesystem::path& source, const Reporter& report) {
  std::map<std::string, const XmlLink*> by_name;
  for (const XmlLink& link : links) {
    if (!by_name.emplace(link.name, &link).second) {
      report.fail(link.place, "duplicate link name '" + link.name + "'");
    }
  }
  if (links.empty()) {
    report.fail({1, 1}, "the robot has no <link>");
  }
  std::map<std::string, const XmlJoint*> parent_joint_of;
  std::map<std::string, int> joint_names;
  for (const XmlJoint& joint : joints) {
    if (!joint_names.emplace(joint.name, 0).second) {
      report.fail(joint.place, "duplicate joint name '" + joint.name + "'");
    }
    if (joint.type != "revolute" && joint.type != "continuous" && joint.type != "prismatic" &&
        joint.type != "fixed") {
      report.fail(joint.place, "joint '" + joint.name + "': unsupported type '" + joint.type +
                                   "' (expected revolute, continuous, prismatic or fixed)");
    }
    if (by_name.count(joint.parent) == 0) {
      report.fail(joint.parent_place,
                  "joint '" + joint.name + "': unknown parent link '" + joint.parent + "'");
    }
    if (by_name.count(joint.child) == 0) {
      report.fail(joint.child_place,
                  "joint '" + joint.name + "': unknown child link '" + joint.child + "'");
    }
    if (joint.parent == joint.child) {
      report.fail(joint.child_place, "joint '" + joint.name + "' connects link '" + joint.child +
                                         "' to itself (cycle)");
    }
    auto [it, inserted] = parent_joint_of.emplace(joint.child, &joint);
    if (!inserted) {
      report.fail(joint.child_place, "joint '" + joint.name + "': link '" + joint.child +
                                         "' already has parent joint '" + it->second->name +
                                         "' (a URDF is a tree)");
    }
  }
  // A cycle: following parents from some link returns to it.
  for (const XmlJoint& joint : joints) {
    std::string at = joint.parent;
    for (std::size_t steps = 0; steps <= joints.size(); ++steps) {
      if (at == joint.child) {
        report.fail(joint.place,
                    "joint '" + joint.name + "' closes a cycle through link '" + joint.child + "'");
      }
      auto it = parent_joint_of.find(at);
      if (it == parent_joint_of.end()) {
        break;
      }
      at = it->second->parent;
    }
  }
  std::vector<const XmlLink*> roots;
  for (const XmlLink& link : links) {
    if (parent_joint_of.count(link.name) == 0) {
      roots.push_back(&link);
    }
  }
  if (roots.size() != 1) {
    report.fail(roots.size() > 1 ? roots[1]->place : links.front().place,
                roots.size() > 1 ? "two root links '" + roots[0]->name + "' and '" +
                                       roots[1]->name + "' (expected one tree)"
                                 : "no root link (every link has a parent: cycle)");
  }
  for (const XmlLink& link : links) {
    for (const auto& [file, place] : link.mesh_files) {
      if (file.empty()) {
        report.fail(place, "<mesh> of link '" + link.name + "' needs a 'filename'");
      }
      if (file.rfind("package://", 0) == 0) {
        report.fail(place, "<mesh> of link '" + link.name + "': 'package://' paths are not " +
                               "supported (use a path relative to the URDF), got '" + file + "'");
      }
      const std::filesystem::path path = resolve_mesh(file, source);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec)) {
        report.fail(
            place, "<mesh> of link '" + link.name + "': missing mesh file '" + path.string() + "'");
      }
    }
  }
  return roots.front()->name;
}

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  X.linear() = q.normalized().toRotationMatrix();
  return X;
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

int UrdfModel::link_index(std::string_view link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

int UrdfModel::joint_index(std::string_view joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  return -1;
}

int UrdfModel::num_dofs() const {
  return static_cast<int>(std::count_if(joints.begin(), joints.end(), [](const UrdfJoint& j) {
    return j.type != JointType::kFixed;
  }));
}

int UrdfModel::dof_of_joint(int joint) const {
  if (joint < 0 || joint >= static_cast<int>(joints.size()) ||
      joints[static_cast<std::size_t>(joint)].type == JointType::kFixed) {
    return -1;
  }
  int dof = 0;
  for (int j = 0; j < joint; ++j) {
    if (joints[static_cast<std::size_t>(j)].type != JointType::kFixed) ++dof;
  }
  return dof;
}

UrdfModel load_urdf(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string() + ": cannot open URDF file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_urdf(text.str(), path);
}

UrdfModel parse_urdf(std::string_view xml, const std::filesystem::path& source) {
  const Reporter report(source);
  const std::string xml_text(xml);
  TiXmlDocument doc;
  doc.Parse(xml_text.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error()) {
    report.fail({doc.ErrorRow(), doc.ErrorCol()}, std::string("malformed XML: ") + doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    report.fail(robot != nullptr ? place_of(robot) : Place{1, 1},
                "expected a <robot> root element");
  }
  std::vector<XmlLink> xml_links;
  std::vector<XmlJoint> xml_joints;
  read_structure(robot, report, xml_links, xml_joints);
  const std::string root = check_structure(xml_links, xml_joints, source, report);

  const urdf::ModelInterfaceSharedPtr parsed = urdf::parseURDF(xml_text);
  if (!parsed) {
    report.fail(place_of(robot), "urdfdom rejected the robot description (see its log)");
  }

  std::map<std::string, const XmlLink*> xml_link_of;
  for (const XmlLink& l : xml_links) xml_link_of[l.name] = &l;
  std::map<std::string, const XmlJoint*> xml_joint_of;
  for (const XmlJoint& j : xml_joints) xml_joint_of[j.name] = &j;

  UrdfModel model;
  model.name = parsed->getName();
  model.source = source;

  // Depth-first from the root, children in document order (parents first).
  std::vector<std::string> order;
  std::vector<const XmlJoint*> joint_order;
  std::map<std::string, std::vector<const XmlJoint*>> children;
  for (const XmlJoint& j : xml_joints) children[j.parent].push_back(&j);
  std::vector<std::pair<std::string, const XmlJoint*>> todo{{root, nullptr}};
  while (!todo.empty()) {
    auto [name, joint] = todo.back();
    todo.pop_back();
    order.push_back(name);
    joint_order.push_back(joint);
    const auto& kids = children[name];
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) todo.emplace_back((*it)->child, *it);
  }

  std::map<std::string, int> index_of;
  for (std::size_t i = 0; i < order.size(); ++i) index_of[order[i]] = static_cast<int>(i);

  for (std::size_t i = 0; i < order.size(); ++i) {
    const urdf::LinkConstSharedPtr src = parsed->getLink(order[i]);
    const XmlLink& xml_link = *xml_link_of.at(order[i]);
    UrdfLink link;
    link.name = order[i];
    if (src->inertial) {
      const urdf::Inertial& in = *src->inertial;
      link.mass_kg = in.mass;
      link.X_LI = to_isometry(in.origin);
      link.inertia_I_kg_m2 << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz,
          in.izz;
    }
    const bool movable_parent = joint_order[i] != nullptr && joint_order[i]->type != "fixed";
    if (!finite(link.mass_kg) || !link.inertia_I_kg_m2.allFinite()) {
      report.fail(xml_link.mass_place, "link '" + link.name + "': mass or inertia is not finite");
    }
    if (link.mass_kg < 0.0 || (movable_parent && link.mass_kg == 0.0)) {
      std::ostringstream what;
      what << "link '" << link.name << "': <mass> must be > 0, got " << link.mass_kg;
      report.fail(xml_link.mass_place, what.str());
    }
    if (link.mass_kg > 0.0) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(link.inertia_I_kg_m2);
      if (eig.eigenvalues().minCoeff() <= 0.0) {
        report.fail(xml_link.mass_place,
                    "link '" + link.name + "': <inertia> must be positive definite");
      }
    }
    for (const urdf::CollisionSharedPtr& c : src->collision_array) {
      if (!c || !c->geometry) continue;
      UrdfCollider collider;
      collider.X_LG = to_isometry(c->origin);
      UrdfGeometry& g = collider.geometry;
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(*c->geometry);
          g.type = GeometryType::kBox;
          g.box_size_m = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
          break;
        }
        case urdf::Geometry::SPHERE:
          g.type = GeometryType::kSphere;
          g.radius_m = static_cast<const urdf::Sphere&>(*c->geometry).radius;
          break;
        case urdf::Geometry::CYLINDER: {
          const auto& cyl = static_cast<const urdf::Cylinder&>(*c->geometry);
          g.type = GeometryType::kCylinder;
          g.radius_m = cyl.radius;
          g.length_m = cyl.length;
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(*c->geometry);
          g.type = GeometryType::kMesh;
          g.mesh_path = resolve_mesh(mesh.filename, source);
          g.mesh_scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
          break;
        }
      }
      link.colliders.push_back(std::move(collider));
    }
    if (i > 0) link.parent_joint = static_cast<int>(i) - 1;
    model.links.push_back(std::move(link));
  }

  for (std::size_t i = 1; i < order.size(); ++i) {
    const XmlJoint& xml_joint = *joint_order[i];
    const urdf::JointConstSharedPtr src = parsed->getJoint(xml_joint.name);
    UrdfJoint joint;
    joint.name = xml_joint.name;
    joint.parent_link = index_of.at(xml_joint.parent);
    joint.child_link = static_cast<int>(i);
    joint.X_PJ = to_isometry(src->parent_to_joint_origin_transform);
    switch (src->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        joint.type = JointType::kRevolute;
        break;
      case urdf::Joint::PRISMATIC:
        joint.type = JointType::kPrismatic;
        break;
      default:
        joint.type = JointType::kFixed;
        break;
    }
    if (joint.type != JointType::kFixed) {
      const Eigen::Vector3d axis(src->axis.x, src->axis.y, src->axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-9) {
        report.fail(xml_joint.place, "joint '" + joint.name + "': <axis> must be non-zero");
      }
      joint.axis_J = axis.normalized();
    }
    if (src->limits) {  // effort and velocity limits hold for continuous joints too
      joint.effort = src->limits->effort;
      joint.velocity = src->limits->velocity;
      if (!(joint.effort >= 0.0) || !(joint.velocity >= 0.0)) {
        report.fail(xml_joint.place,
                    "joint '" + joint.name + "': <limit> effort and velocity must be >= 0");
      }
    }
    if (src->limits && src->type != urdf::Joint::CONTINUOUS) {
      joint.lower = src->limits->lower;
      joint.upper = src->limits->upper;
      if (joint.lower > joint.upper) {
        std::ostringstream what;
        what << "joint '" << joint.name << "': <limit> lower " << joint.lower << " is above upper "
             << joint.upper;
        report.fail(xml_joint.place, what.str());
      }
      joint.has_limits = joint.type != JointType::kFixed && joint.lower < joint.upper;
    }
    if (src->dynamics) {
      joint.damping = src->dynamics->damping;
      joint.friction = src->dynamics->friction;
      if (!(joint.damping >= 0.0)) {
        report.fail(xml_joint.place, "joint '" + joint.name + "': <dynamics> damping must be >= 0");
      }
      if (!(joint.friction >= 0.0)) {
        report.fail(xml_joint.place,
                    "joint '" + joint.name + "': <dynamics> friction must be >= 0");
      }
    }
    model.joints.push_back(std::move(joint));
  }
  return model;
}

}  // namespace tandem
