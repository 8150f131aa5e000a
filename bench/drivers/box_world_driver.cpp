// Fixed work: the ARMAR-III box-carry world (fixed base on the ground, elbows bent, a 2 kg box
// welded between the hands) stepped 2000 times at 1 ms under a joint-space PD hold, as
// bench_engine's world_step/armar3_box times it.
#include <filesystem>

#include "driver_support.hpp"
#include "support/pd_hold.hpp"
#include "tandem/engine/world.hpp"

int main() {
  using namespace tandem;
  const std::filesystem::path source(TANDEM_SOURCE_DIR);
  World world;
  world.add_ground();
  const UrdfModel model = load_urdf(source / "robots/armar3/armar3.urdf");
  const MultiBodyHandle robot = world.add_multibody(model, Eigen::Isometry3d::Identity(), true);
  MultiBody& mb = world.multibody(robot);
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(mb.num_dofs());
  q0[mb.dof_index("right_elbow")] = -1.2;
  q0[mb.dof_index("left_elbow")] = -1.2;
  mb.set_joint_positions(q0);
  bench::PdHold hold(mb, q0);
  const int right_hand = mb.link_index("right_hand");
  const int left_hand = mb.link_index("left_hand");
  const Eigen::Vector3d mid =
      0.5 * (mb.link_pose(right_hand).translation() + mb.link_pose(left_hand).translation());
  Eigen::Isometry3d X_WBox = Eigen::Isometry3d::Identity();
  X_WBox.translation() = Eigen::Vector3d(mid.x() + 0.05, mid.y(), mid.z());
  const BodyHandle box = world.add_box("box", Eigen::Vector3d(0.2, 0.3, 0.15), 2.0, X_WBox);
  world.make_grasp(robot, right_hand, box);
  world.make_grasp(robot, left_hand, box);
  const long steps = drivers::with_extra_work(2000);
  for (long k = 0; k < steps; ++k) {
    hold.apply();
    world.step();
  }
  if (world.diverged()) return 3;
  drivers::print_checksum("box_world", world.body_pose(box).translation().sum());
  return 0;
}
