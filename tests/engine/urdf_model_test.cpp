#include "tandem/engine/urdf_model.hpp"

#include <gtest/gtest.h>

#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

std::filesystem::path data(const std::string& name) {
  return std::filesystem::path(TANDEM_SOURCE_DIR) / "tests/engine/data" / name;
}

// Loads `file` expecting InputError and returns its message.
std::string error_of(const std::string& file) {
  try {
    load_urdf(data(file));
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << file << " loaded without error";
  return {};
}

TEST(UrdfModel, LoadsArmInParentFirstOrder) {
  const UrdfModel model = load_urdf(data("arm2.urdf"));
  EXPECT_EQ(model.name, "arm2");
  ASSERT_EQ(model.links.size(), 5u);
  ASSERT_EQ(model.joints.size(), 4u);
  EXPECT_EQ(model.links[0].name, "base");
  EXPECT_EQ(model.links[1].name, "upper");
  EXPECT_EQ(model.links[4].name, "hand");
  EXPECT_EQ(model.num_dofs(), 2);
  EXPECT_EQ(model.dof_of_joint(model.joint_index("elbow")), 1);
  EXPECT_EQ(model.dof_of_joint(model.joint_index("wrist")), -1);
  for (std::size_t i = 0; i < model.joints.size(); ++i) {
    EXPECT_EQ(model.joints[i].child_link, static_cast<int>(i) + 1);
    EXPECT_LT(model.joints[i].parent_link, model.joints[i].child_link);
  }
  const UrdfJoint& shoulder = model.joints[0];
  EXPECT_EQ(shoulder.type, JointType::kRevolute);
  EXPECT_TRUE(shoulder.has_limits);
  EXPECT_DOUBLE_EQ(shoulder.lower, -2.5);
  EXPECT_DOUBLE_EQ(shoulder.damping, 0.5);
  EXPECT_TRUE(shoulder.axis_J.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(shoulder.X_PJ.translation().z(), 0.5);
  const UrdfLink& upper = model.links[1];
  EXPECT_DOUBLE_EQ(upper.mass_kg, 2.0);
  EXPECT_DOUBLE_EQ(upper.inertia_I_kg_m2(1, 1), 0.03);
  ASSERT_EQ(upper.colliders.size(), 1u);
  EXPECT_EQ(upper.colliders[0].geometry.type, GeometryType::kBox);
  EXPECT_DOUBLE_EQ(upper.colliders[0].geometry.box_size_m.x(), 0.36);
  EXPECT_EQ(model.links[2].colliders[0].geometry.type, GeometryType::kCylinder);
}

TEST(UrdfModel, ContinuousJointIsRevoluteWithoutLimits) {
  const UrdfModel model = load_urdf(data("pendulum.urdf"));
  ASSERT_EQ(model.joints.size(), 1u);
  EXPECT_EQ(model.joints[0].type, JointType::kRevolute);
  EXPECT_FALSE(model.joints[0].has_limits);
  EXPECT_EQ(model.links[0].mass_kg, 0.0);
}

TEST(UrdfModel, UnknownParentNamesFileLineAndLink) {
  const std::string message = error_of("unknown_parent.urdf");
  EXPECT_NE(message.find("unknown_parent.urdf:8:"), std::string::npos) << message;
  EXPECT_NE(message.find("joint 'j1': unknown parent link 'bsae'"), std::string::npos) << message;
}

TEST(UrdfModel, CycleIsReported) {
  const std::string message = error_of("cycle.urdf");
  EXPECT_NE(message.find("cycle.urdf:"), std::string::npos) << message;
  // a -> b -> a: every link has one parent, the first joint of the loop (line 9) is named.
  EXPECT_NE(message.find("cycle.urdf:9:3: joint 'a_to_b' closes a cycle through link 'b'"),
            std::string::npos)
      << message;
}

TEST(UrdfModel, ZeroMassNamesTheMassElement) {
  const std::string message = error_of("zero_mass.urdf");
  EXPECT_NE(message.find("zero_mass.urdf:6:"), std::string::npos) << message;
  EXPECT_NE(message.find("link 'arm': <mass> must be > 0, got 0"), std::string::npos) << message;
}

TEST(UrdfModel, MissingMeshNamesTheMeshElementAndPath) {
  const std::string message = error_of("missing_mesh.urdf");
  EXPECT_NE(message.find("missing_mesh.urdf:5:"), std::string::npos) << message;
  EXPECT_NE(message.find("missing mesh file"), std::string::npos) << message;
  EXPECT_NE(message.find("no_such_mesh.stl"), std::string::npos) << message;
}

TEST(UrdfModel, UnsupportedJointType) {
  const std::string message = error_of("floating_joint.urdf");
  EXPECT_NE(message.find("floating_joint.urdf:7:"), std::string::npos) << message;
  EXPECT_NE(message.find("unsupported type 'floating'"), std::string::npos) << message;
}

TEST(UrdfModel, MissingFileAndMalformedXml) {
  try {
    load_urdf(data("does_not_exist.urdf"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.urdf: cannot open"), std::string::npos);
  }
  try {
    parse_urdf("<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n", "inline.urdf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inline.urdf:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed XML"), std::string::npos) << e.what();
  }
}

TEST(UrdfModel, SecondParentIsRejected) {
  try {
    parse_urdf(
        "<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<link name=\"c\"/>\n"
        "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>\n"
        "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>\n"
        "</robot>\n",
        "two_parents.urdf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two_parents.urdf:6:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("link 'c' already has parent joint 'j1'"),
              std::string::npos)
        << e.what();
  }
}

TEST(UrdfModel, NegativeFrictionOrEffortIsRejected) {
  for (const char* extras :
       {"<dynamics friction=\"-1\"/>", "<limit effort=\"-3\" velocity=\"1\"/>"}) {
    try {
      parse_urdf(std::string("<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\">"
                             "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" "
                             "ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n"
                             "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/>"
                             "<child link=\"b\"/><axis xyz=\"0 0 1\"/>") +
                     extras + "</joint>\n</robot>\n",
                 "rubbing.urdf");
      ADD_FAILURE() << extras << " was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("rubbing.urdf:4:"), std::string::npos) << what;
      EXPECT_NE(what.find("joint 'j'"), std::string::npos) << what;
      EXPECT_NE(what.find("must be >= 0"), std::string::npos) << what;
    }
  }
}

TEST(UrdfModel, TwoRootsAreRejected) {
  try {
    parse_urdf("<robot name=\"x\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n</robot>\n",
               "two.urdf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two.urdf:3:1: two root links 'a' and 'b'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tandem
