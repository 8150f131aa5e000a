#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/episode.hpp"

namespace tandem {

/// The worlds of all epochs of a task that learns from one epoch to the next, built before the
/// loop (so that nothing allocates in it) and stepped one after the other: epoch e runs in a
/// fresh world e, an epoch a window of run_episode(). `Extra` is what the task keeps beside each
/// world (its prepared grasps, a soft body's handle). The recording follows the epochs: it sees
/// the current epoch's world.
template <class Extra>
class EpochWorlds final : public EpisodeWorld {
 public:
  struct Epoch {
    std::unique_ptr<BulletArmsWorld> arms;
    Extra extra{};
  };

  explicit EpochWorlds(std::vector<Epoch> epochs) : epochs_(std::move(epochs)) {}

  Plant plant() const override { return Plant::kBullet; }
  int arms() const override { return current().arms(); }
  void observe(int arm, ArmObservation& observation) override {
    current().observe(arm, observation);
  }
  void command(int arm, const ArmCommand& command) override { current().command(arm, command); }
  void step() override { current().step(); }
  const Status& status() const override { return current().status(); }
  const World* bullet_world() const override { return current().bullet_world(); }

  BulletArmsWorld& current() { return *epochs_[index()].arms; }
  const BulletArmsWorld& current() const { return *epochs_[index()].arms; }
  /// What the task keeps beside the current epoch's world.
  const Extra& extra() const { return epochs_[index()].extra; }
  int epoch() const { return epoch_; }
  int epochs() const { return static_cast<int>(epochs_.size()); }
  /// Moves on to the next epoch's world; false after the last.
  bool next() {
    if (epoch_ + 1 >= epochs()) return false;
    ++epoch_;
    return true;
  }

 private:
  std::size_t index() const { return static_cast<std::size_t>(epoch_); }

  std::vector<Epoch> epochs_;
  int epoch_ = 0;
};

}  // namespace tandem
