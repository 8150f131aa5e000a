// `pedal-crank` (P2 IV-A, Fig 5-6): two arms turn a crank by pushing its two pedals, each arm
// under its own periodic DMP, in counter-phase. ARMAR-III's two arms (`robots=armar3`) or two
// KUKA LWRs side by side (`robots=lwr-pair`) stand before a crank whose axle is fixed along y of
// W; its pedals (spheres of `pedal.radius_m`) sit at `crank.radius_m` on opposite sides, each in
// the sagittal plane of one hand, so each pedal turns in its own arm's x-z plane as on P2's
// vertically mounted pedal racer. The crank is a btMultiBody of one revolute joint with Coulomb
// friction `crank.friction_nm` and viscous damping `crank.damping_nms_per_rad`.
//
// The hands are not welded to the pedals: each hand carries a paddle (a thin plate welded to it,
// its face towards +x of W) and pushes its pedal from behind, keeping contact by force only. A
// pedal above the axle moves forward, so a push along +x drives the crank there and brakes it
// below the axle; the reference force is a sine in counter-phase,
//   F_des,a(phi) = F_0 + A cos(phi + a pi),
// whose difference between the arms drives the crank on average by A R. The crank is a flywheel
// (`crank.inertia_kg_m2`) started at the DMPs' speed, with a light load (friction and damping):
// the arms keep it at Omega while the crank leads their phase a little, where the reference's
// torque meets the load (a load near A R, or a light crank, stalls it under the feedback alone:
// pushes along x alone cannot carry it through the dead points once it lags).
//
// Each arm's DMP (x, y, z of its TCP in W) is fitted to a demonstration that follows its pedal's
// circle exactly in z and with too small an amplitude in x (`dmp.x_amplitude_fraction` of the
// radius), so that it does not keep contact (P2 IV-A). Its coupling acts on x at velocity level
// (P2 eq 6-8), C = k (F_des - F) [+ c_ff(phi)], with F the force estimate of the virtual spring
// to its pedal (P2 eq 9), F = k_env (x_face - x_pedal) from the hand's measured TCP and the
// pedal's measured position (the pedal's contact stiffness is k_env, so while touching it is the
// contact force; apart it is negative, the gap times k_env) plus uniform noise of half width
// `noise.force_n`; `force.estimate=commanded` puts the DMP's commanded hand in the spring
// instead (P2's perfectly tracking R1 = 1), which the arm's tracking lag makes a poor estimate.
// `fb` uses the feedback alone, `fb+ff` adds the feed-forward of plug-in repetitive control (P2 eq
// 12-14) encoded over the phase by ILWR (P2 eq 11), learning from `learn.start_s` on; `none` is the
// DMP alone.
//
// Metrics per period (`cycles`): `<arm>_force_rms_n` (the true contact force's error from the
// reference), `<arm>_contact_fraction` (ticks with the paddle pressing the pedal by more than
// `contact.threshold_n`), `crank_speed_rad_s` (mean) and `crank_speed_ripple_rad_s` (its rms
// about the mean); overall the same over the last `metric.last_periods` periods, with
// `contact_fraction` the smaller arm's, `force_rms_n` over both arms, and `crank_speed_error`,
// |mean speed - Omega| / Omega.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tandem/core/format.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/engine/urdf_model.hpp"
#include "tandem/primitives/basis.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/periodic_dmp.hpp"
#include "tandem/primitives/repetitive_control.hpp"
#include "tandem/robots/ik.hpp"
#include "tandem/tasks/armar3_start.hpp"
#include "tandem/tasks/assets.hpp"
#include "tandem/tasks/bullet_arms.hpp"
#include "tandem/tasks/param_binding.hpp"
#include "tandem/tasks/rc_params.hpp"
#include "tandem/tasks/schema_pieces.hpp"
#include "tandem/tasks/task.hpp"

namespace tandem {

namespace {

enum class Controller { kFbFf, kFb, kNone };
enum class Robots { kArmar3, kLwrPair };
enum class ForceEstimate { kCommanded, kMeasured };

const ChoiceTable<Controller> kControllers{
    {"fb+ff", Controller::kFbFf}, {"fb", Controller::kFb}, {"none", Controller::kNone}};
const ChoiceTable<Robots> kRobots{{"armar3", Robots::kArmar3}, {"lwr-pair", Robots::kLwrPair}};
const ChoiceTable<ForceEstimate> kEstimates{{"commanded", ForceEstimate::kCommanded},
                                            {"measured", ForceEstimate::kMeasured}};

// The paddle on each hand: a plate of this thickness (along x of W), width (y) and height (z),
// its back face this far ahead of the TCP along x.
constexpr double kPaddleThicknessM = 0.01;
constexpr double kPaddleWidthM = 0.08;
constexpr double kPaddleHeightM = 0.4;
constexpr double kPaddleGapM = 0.07;
constexpr double kPaddleMassKg = 0.05;
// The paddle's face from the TCP along x of W.
constexpr double kFaceAheadM = kPaddleGapM + kPaddleThicknessM;
// Phases of the reach check around the pedal's circle.
constexpr int kReachSamples = 24;
// A force estimate beyond this means the world ran away [N].
constexpr double kDivergedForceN = 1e4;

struct PedalCrankConfig {
  WorldConfig world;
  Robots robots = Robots::kArmar3;
  double armar_shoulder1_rad = 0.0;
  double armar_elbow_rad = 0.0;
  int periods = 0;
  double frequency_hz = 0.0;
  double radius_m = 0.0;
  double friction_nm = 0.0;
  double damping_nms_per_rad = 0.0;
  double inertia_kg_m2 = 0.0;
  double forward_m = 0.0;
  double pedal_radius_m = 0.0;
  double spring_n_per_m = 0.0;
  double pedal_stiffness_n_per_m = 0.0;
  double pedal_damping_n_s_per_m = 0.0;
  double pedal_friction = 0.0;
  int kernels = 0;
  double x_amplitude_fraction = 0.0;
  double force_mean_n = 0.0;
  double force_amplitude_n = 0.0;
  ForceEstimate estimate = ForceEstimate::kCommanded;
  double noise_force_n = 0.0;
  double fb_k_m_per_n = 0.0;
  double rc_k = 0.0;
  double rc_epsilon = 0.0;
  double rc_alpha0 = 0.0;
  double rc_forgetting = 0.0;
  int rc_bins = 0;
  double learn_start_s = 0.0;
  double threshold_n = 0.0;
  int last_periods = 0;
  ImpedanceConfig impedance;
  double goal_contact_fraction = 0.0;
  double goal_speed_error = 0.0;
};

ParamBinding<PedalCrankConfig> make_binding() {
  using C = PedalCrankConfig;
  const auto positive = ParamRange::positive();
  const auto non_negative = ParamRange::non_negative();
  ParamBinding<C> b;
  b.include(&C::world, world_binding(WorldConfig{1e-3, 10, 500.0}, true));
  b.choice("robots", &C::robots, kRobots, Robots::kArmar3,
           "ARMAR-III's two arms, or two KUKA LWRs side by side");
  b.real("armar.shoulder1_rad", &C::armar_shoulder1_rad, 0.7, ParamRange::closed(-1.8, 1.3), "rad",
         "ARMAR-III's start: both shoulder1 joints (positive swings the upper arms back)");
  b.real("armar.elbow_rad", &C::armar_elbow_rad, -1.6, ParamRange::closed(-1.99, 0.9), "rad",
         "ARMAR-III's start: both elbows (negative bends them)");
  b.integer("periods", &C::periods, 25, ParamRange::closed(2, 1000), "crank periods simulated");
  b.real("dmp.frequency_hz", &C::frequency_hz, 0.5, ParamRange::closed(0.1, 2.0), "Hz",
         "frequency Omega / 2 pi of both DMPs, the crank's intended speed");
  b.real("crank.radius_m", &C::radius_m, 0.08, positive, "m",
         "distance of each pedal from the axle (refused beyond the hands' reach)");
  b.real("crank.friction_nm", &C::friction_nm, 0.02, non_negative, "N m",
         "Coulomb friction of the crank's axle");
  b.real("crank.damping_nms_per_rad", &C::damping_nms_per_rad, 0.01, non_negative, "N m s/rad",
         "viscous damping of the crank's axle");
  b.real("crank.inertia_kg_m2", &C::inertia_kg_m2, 0.5, positive, "kg m^2",
         "the crank's moment of inertia about its axle");
  b.real("crank.forward_m", &C::forward_m, 0.0, ParamRange::closed(-0.3, 0.3), "m",
         "axle this far ahead (x of W) of the pedals' contact with the hands at their start");
  b.real("pedal.radius_m", &C::pedal_radius_m, 0.025, ParamRange::closed(0.005, 0.1), "m",
         "radius of each pedal (a sphere)");
  b.real("spring.stiffness_n_per_m", &C::spring_n_per_m, 2000.0, positive, "N/m",
         "k_env of the virtual spring from the hand's paddle to its pedal (P2 eq 9); equal to "
         "pedal.stiffness_n_per_m, it is the contact force while they touch");
  b.real("pedal.stiffness_n_per_m", &C::pedal_stiffness_n_per_m, 2000.0, positive, "N/m",
         "contact stiffness between a paddle and its pedal");
  b.real("pedal.damping_n_s_per_m", &C::pedal_damping_n_s_per_m, 150.0, non_negative, "N s/m",
         "contact damping between a paddle and its pedal");
  b.real("pedal.friction", &C::pedal_friction, 0.3, ParamRange::closed(0.0, 2.0), "",
         "friction between a paddle and its pedal");
  b.integer("dmp.kernels", &C::kernels, 50, ParamRange::closed(2, 500),
            "von Mises kernels of each DMP and of c_ff");
  b.real("dmp.x_amplitude_fraction", &C::x_amplitude_fraction, 0.8, ParamRange::closed(0.0, 1.5),
         "", "the demonstration's x amplitude as a fraction of crank.radius_m (1: the pedal's)");
  b.real("force.mean_n", &C::force_mean_n, 8.0, ParamRange::closed(0.0, 100.0), "N",
         "F_0, mean of each arm's reference force along x");
  b.real("force.amplitude_n", &C::force_amplitude_n, 2.0, ParamRange::closed(0.0, 100.0), "N",
         "A, amplitude of the sinusoidal reference, in counter-phase between the arms");
  b.choice("force.estimate", &C::estimate, kEstimates, ForceEstimate::kMeasured,
           "the hand's position in the virtual spring of P2 eq 9: the DMP's command (P2's R1 = 1) "
           "or the measured TCP");
  b.real("noise.force_n", &C::noise_force_n, 0.5, ParamRange::closed(0.0, 50.0), "N",
         "half width of the uniform noise on each force estimate");
  b.real("fb.k", &C::fb_k_m_per_n, 0.03, non_negative, "m/N",
         "feedback gain k of c_fb = k (F_des - F) (P2 eq 8)");
  b.real("rc.k_rc", &C::rc_k, 0.02, positive, "m/N",
         "learning gain L = k_RC of repetitive control (P2 eq 12)");
  b.real("rc.epsilon", &C::rc_epsilon, 0.7, {0.0, 1.0, true, false}, "",
         "robustness factor epsilon of the Q filter (P2 eq 13; 0.7 on the robot)");
  b.real("rc.alpha0", &C::rc_alpha0, 0.5, {0.0, 1.0, true, true}, "",
         "alpha_0 of Q; alpha_1 = (1 - alpha_0) / 2 (P2 eq 14)");
  b.real("rc.forgetting", &C::rc_forgetting, 0.99, {0.0, 1.0, true, false}, "",
         "forgetting factor lambda of the ILWR encoding c_ff (P2 eq 11)");
  b.integer("rc.samples_per_period", &C::rc_bins, 100, ParamRange::closed(3, 100000),
            "T, phase bins of the RC period delay line");
  b.real("learn.start_s", &C::learn_start_s, 20.0, non_negative, "s",
         "time at which repetitive learning starts (P2 IV-A: 20 s)");
  b.real("contact.threshold_n", &C::threshold_n, 0.5, ParamRange::closed(0.0, 10.0), "N",
         "a paddle touches its pedal while it presses it by more than this");
  b.integer("metric.last_periods", &C::last_periods, 5, ParamRange::closed(1, 1000),
            "the overall metrics are over this many last periods");
  b.include(&C::impedance, impedance_binding("impedance", {1000.0, 1000.0, 100.0, 80.0, 2.0}));
  b.real("goal.contact_fraction", &C::goal_contact_fraction, 0.95, ParamRange::closed(0.0, 1.0), "",
         "goal: each paddle touches its pedal over at least this of the last periods");
  b.real("goal.speed_error", &C::goal_speed_error, 0.05, positive, "",
         "goal: the crank's mean speed over the last periods within this fraction of Omega");
  return b;
}

// The crank as URDF: a massless fixed mount, the axle (revolute about y) and the crank link with
// the two pedals, pedal 0 at +R along z of the link at y0, pedal 1 at -R at y1 (y of W relative
// to the axle's centre).
std::string crank_urdf(const PedalCrankConfig& c, double y0_m, double y1_m) {
  std::ostringstream s;
  s.precision(17);
  const double i = c.inertia_kg_m2;
  s << "<robot name=\"crank\">\n"
    << "  <link name=\"crank_mount\"/>\n"
    << "  <link name=\"crank\">\n"
    << "    <inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"1.0\"/>"
    << "<inertia ixx=\"" << i << "\" ixy=\"0\" ixz=\"0\" iyy=\"" << i << "\" iyz=\"0\" izz=\"" << i
    << "\"/></inertial>\n";
  const double ys[2] = {y0_m, y1_m};
  const double zs[2] = {c.radius_m, -c.radius_m};
  for (int p = 0; p < 2; ++p) {
    s << "    <collision><origin xyz=\"0 " << ys[p] << " " << zs[p]
      << "\" rpy=\"0 0 0\"/><geometry><sphere radius=\"" << c.pedal_radius_m
      << "\"/></geometry></collision>\n";
  }
  s << "  </link>\n"
    << "  <joint name=\"crank_axle\" type=\"revolute\">\n"
    << "    <parent link=\"crank_mount\"/><child link=\"crank\"/>\n"
    << "    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 1 0\"/>\n"
    << "    <limit effort=\"0\" velocity=\"0\"/>\n"
    << "    <dynamics damping=\"" << c.damping_nms_per_rad << "\" friction=\"" << c.friction_nm
    << "\"/>\n"
    << "  </joint>\n"
    << "</robot>\n";
  return s.str();
}

// Where things are: the axle's centre, each arm's pedal plane y, and the TCP orientations.
struct CrankLayout {
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  double pedal_y_m[2] = {0.0, 0.0};
  Eigen::Matrix3d R_WT[2] = {Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()};
};

// Pedal a's centre at crank angle psi: pedal 0 at the top at psi = 0, moving forward (+x).
Eigen::Vector3d pedal_W(const CrankLayout& l, double radius_m, int a, double psi_rad) {
  const double angle = psi_rad + (a == 0 ? 0.0 : std::numbers::pi);
  return Eigen::Vector3d(l.centre_W.x() + radius_m * std::sin(angle), l.pedal_y_m[a],
                         l.centre_W.z() + radius_m * std::cos(angle));
}

// The TCP position at which arm a's paddle face just touches its pedal at crank angle psi.
Eigen::Vector3d touching_tcp_W(const PedalCrankConfig& c, const CrankLayout& l, double radius_m,
                               int a, double psi_rad) {
  return pedal_W(l, radius_m, a, psi_rad) -
         Eigen::Vector3d(c.pedal_radius_m + kFaceAheadM, 0.0, 0.0);
}

// The reference force of arm a at DMP phase phi.
double reference_force_n(const PedalCrankConfig& c, int a, double phase_rad) {
  return c.force_mean_n +
         c.force_amplitude_n * std::cos(phase_rad + (a == 0 ? 0.0 : std::numbers::pi));
}

// The Bullet world with the crank's sensing: each arm's force estimate replaces the x of its
// wrist reading before its controller sees it (F_env_W's x).
class CrankWorld final : public EpisodeWorld {
 public:
  CrankWorld(std::unique_ptr<BulletArmsWorld> arms, const PedalCrankConfig& c,
             MultiBodyHandle crank, const BodyHandle paddles[2], std::mt19937_64& noise)
      : arms_(std::move(arms)),
        c_(c),
        crank_(crank),
        paddles_{paddles[0], paddles[1]},
        noise_(noise),
        qdot_(Eigen::VectorXd::Zero(1)),
        q_(Eigen::VectorXd::Zero(1)) {
    const UrdfModel& model = arms_->scene().world().multibody(crank).model();
    for (int p = 0; p < 2; ++p) p_LPedal_[p] = model.links[1].colliders[p].X_LG.translation();
  }

  Plant plant() const override { return Plant::kBullet; }
  int arms() const override { return 2; }
  void observe(int arm, ArmObservation& o) override {
    arms_->observe(arm, o);
    const World& w = arms_->scene().world();
    const MultiBody& crank = w.multibody(crank_);
    pedal_W_[arm] = crank.link_pose(1) * p_LPedal_[arm];
    // P2 eq 9 with the measured TCP as y_r1 or (`commanded`) the command of the last tick, as
    // P2's perfectly tracking R1 = 1 (the measured TCP before the first command).
    const bool commanded = c_.estimate == ForceEstimate::kCommanded && commanded_[arm];
    const double hand_x_m = commanded ? commanded_x_m_[arm] : o.X_WTcp.translation().x();
    const double face_x_m = hand_x_m + kFaceAheadM;
    const double pedal_back_x_m = pedal_W_[arm].x() - c_.pedal_radius_m;
    const double base_n = c_.spring_n_per_m * (face_x_m - pedal_back_x_m);
    estimate_n_[arm] = base_n + uniform_symmetric(noise_, c_.noise_force_n);
    o.F_env_W[0] = estimate_n_[arm];
  }
  void command(int arm, const ArmCommand& command) override {
    commanded_x_m_[arm] = command.X_WT.translation().x();
    commanded_[arm] = true;
    arms_->command(arm, command);
  }
  void step() override { arms_->step(); }
  const Status& status() const override { return arms_->status(); }
  const World* bullet_world() const override { return arms_->bullet_world(); }

  // The paddle's push on its pedal along +x of W in the last physics step.
  double contact_force_n(int arm) const {
    return -arms_->scene()
                .world()
                .contact_between(paddles_[arm], BodyRef(crank_, 1))
                .force_on_a_W.x();
  }
  double crank_speed_rad_s() {
    arms_->scene().world().multibody(crank_).joint_velocities(qdot_);
    return qdot_[0];
  }
  double crank_angle_rad() {
    arms_->scene().world().multibody(crank_).joint_positions(q_);
    return q_[0];
  }
  const Eigen::Vector3d& pedal_W(int arm) const { return pedal_W_[arm]; }
  double estimate_n(int arm) const { return estimate_n_[arm]; }

 private:
  std::unique_ptr<BulletArmsWorld> arms_;
  const PedalCrankConfig& c_;
  MultiBodyHandle crank_;
  BodyHandle paddles_[2];
  std::mt19937_64& noise_;
  Eigen::Vector3d p_LPedal_[2];
  Eigen::Vector3d pedal_W_[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double estimate_n_[2] = {0.0, 0.0};
  double commanded_x_m_[2] = {0.0, 0.0};
  bool commanded_[2] = {false, false};
  Eigen::VectorXd qdot_;
  Eigen::VectorXd q_;
};

// One arm: a periodic DMP of its TCP position in W at a fixed orientation, coupled on x at
// velocity level to its force error (P2 eq 6-8), with the RC feed-forward of P2 eq 11-14 for
// `fb+ff`.
class PedalController final : public ArmController {
 public:
  PedalController(const PedalCrankConfig& c, Controller kind, int arm, PeriodicDmpFit fit,
                  const Eigen::Matrix3d& R_WT, double dt_s)
      : c_(c),
        kind_(kind),
        arm_(arm),
        dt_s_(dt_s),
        dmp_(std::move(fit.dmp)),
        state_(fit.initial_state),
        workspace_(dmp_.make_workspace()),
        activation_(dmp_.kernels()),
        rc_(1, repetitive_control_params(c)),
        ff_(dmp_.kernels(), 1, phase_feedforward_params(c)),
        error_(Eigen::VectorXd::Zero(1)),
        u_rc_(Eigen::VectorXd::Zero(1)),
        c_ff_(Eigen::VectorXd::Zero(1)),
        coupling_(Eigen::VectorXd::Zero(3)),
        no_acceleration_(Eigen::VectorXd::Zero(3)),
        R_WT_(R_WT) {}

  void step(const ArmObservation& o, const PeerMessage* /*peer*/, ArmCommand& command) override {
    tcp_W_ = o.X_WTcp.translation();
    phase_rad_ = state_.phase_rad;
    measured_n_ = o.F_env_W[0];
    desired_n_ = reference_force_n(c_, arm_, phase_rad_);
    error_[0] = desired_n_ - measured_n_;
    dmp_.basis().evaluate(phase_rad_, activation_);
    c_fb_ = kind_ == Controller::kNone ? 0.0 : c_.fb_k_m_per_n * error_[0];
    if (kind_ == Controller::kFbFf && o.time_s >= c_.learn_start_s) {
      ff_.evaluate(activation_, c_ff_);
      rc_.step(phase_rad_, error_, u_rc_);
      ff_.update(activation_, u_rc_);
    }
    coupling_[0] = c_fb_ + c_ff_[0];
    dmp_.step(state_, dt_s_, workspace_, activation_, coupling_, no_acceleration_);
    command.mode = CommandMode::kImpedance;
    command.X_WT.linear() = R_WT_;
    command.X_WT.translation() = state_.y;
    command.V_WT_W.setZero();
    command.V_WT_W.head<3>() = dmp_.omega_rad_per_s() * (state_.z + coupling_);
    c_.impedance.apply(command);
  }

  const Eigen::Vector3d& tcp_W() const { return tcp_W_; }
  const Eigen::VectorXd& desired_W() const { return state_.y; }
  double phase_rad() const { return phase_rad_; }
  double desired_n() const { return desired_n_; }
  double measured_n() const { return measured_n_; }
  double c_fb() const { return c_fb_; }
  double c_ff() const { return c_ff_[0]; }

 private:
  const PedalCrankConfig& c_;
  Controller kind_;
  int arm_;
  double dt_s_;
  PeriodicDmp dmp_;
  PeriodicDmpState state_;
  PeriodicDmpWorkspace workspace_;
  BasisActivation activation_;
  RepetitiveControl rc_;
  PhaseFeedforward ff_;
  Eigen::VectorXd error_, u_rc_, c_ff_, coupling_;
  const Eigen::VectorXd no_acceleration_;
  Eigen::Matrix3d R_WT_;
  Eigen::Vector3d tcp_W_ = Eigen::Vector3d::Zero();
  double phase_rad_ = 0.0;
  double measured_n_ = 0.0;
  double desired_n_ = 0.0;
  double c_fb_ = 0.0;
};

const char* const kArmNames[2] = {"right", "left"};

// Per period: each arm's true force error and contact, the crank's speed; the trace.
class PedalHooks final : public EpisodeHooks {
 public:
  PedalHooks(const PedalCrankConfig& c, TraceRecorder& trace, CrankWorld& world,
             const PedalController& right, const PedalController& left)
      : c_(c),
        trace_(trace),
        world_(world),
        arm_{&right, &left},
        cycles_(c.periods,
                {"right_force_rms_n", "left_force_rms_n", "right_contact_fraction",
                 "left_contact_fraction", "crank_speed_rad_s", "crank_speed_ripple_rad_s"}) {
    for (int a = 0; a < 2; ++a) {
      const std::string p = kArmNames[a];
      col_[a][0] = trace.add_column(p + "_tcp_x_m");
      col_[a][1] = trace.add_column(p + "_tcp_z_m");
      col_[a][2] = trace.add_column(p + "_desired_x_m");
      col_[a][3] = trace.add_column(p + "_pedal_x_m");
      col_[a][4] = trace.add_column(p + "_force_estimate_n");
      col_[a][5] = trace.add_column(p + "_contact_force_n");
      col_[a][6] = trace.add_column(p + "_force_desired_n");
      col_[a][7] = trace.add_column(p + "_c_fb_m");
      col_[a][8] = trace.add_column(p + "_c_ff_m");
    }
    col_angle_ = trace.add_column("crank_angle_rad");
    col_speed_ = trace.add_column("crank_speed_rad_s");
  }

  Status after_tick(const ArmObservation& o, bool recording) override {
    // The contact of the physics steps since the last tick, which the commands just sent follow.
    const double speed = world_.crank_speed_rad_s();
    for (int a = 0; a < 2; ++a) {
      const PedalController& arm = *arm_[a];
      const double contact_n = world_.contact_force_n(a);
      if (!std::isfinite(arm.measured_n()) || std::abs(arm.measured_n()) > kDivergedForceN) {
        return Status::diverged(std::string(kArmNames[a]) +
                                " force estimate at t=" + format_double(o.time_s) + " s");
      }
      if (recording) {
        trace_.set(col_[a][0], arm.tcp_W().x());
        trace_.set(col_[a][1], arm.tcp_W().z());
        trace_.set(col_[a][2], arm.desired_W()[0]);
        trace_.set(col_[a][3], world_.pedal_W(a).x());
        trace_.set(col_[a][4], arm.measured_n());
        trace_.set(col_[a][5], contact_n);
        trace_.set(col_[a][6], arm.desired_n());
        trace_.set(col_[a][7], arm.c_fb());
        trace_.set(col_[a][8], arm.c_ff());
      }
      error_[a].add(arm.desired_n() - contact_n);
      if (contact_n > c_.threshold_n) ++contact_ticks_[a];
    }
    if (recording) {
      trace_.set(col_angle_, world_.crank_angle_rad());
      trace_.set(col_speed_, speed);
    }
    speed_.add(speed);
    ++ticks_;
    return Status::ok();
  }

  void end_window(int window) override {
    if (window < c_.periods) {
      MetricSet& m = cycles_[window];
      const double ticks = static_cast<double>(std::max<std::int64_t>(ticks_, 1));
      for (int a = 0; a < 2; ++a) {
        m.set(a == 0 ? "right_force_rms_n" : "left_force_rms_n", error_[a].rms());
        m.set(a == 0 ? "right_contact_fraction" : "left_contact_fraction",
              static_cast<double>(contact_ticks_[a]) / ticks);
      }
      const double mean = speed_.mean();
      m.set("crank_speed_rad_s", mean);
      const double variance = speed_.squares / ticks - mean * mean;
      m.set("crank_speed_ripple_rad_s", std::sqrt(std::max(variance, 0.0)));
    }
    for (int a = 0; a < 2; ++a) {
      error_[a].clear();
      contact_ticks_[a] = 0;
    }
    speed_.clear();
    ticks_ = 0;
  }

  std::vector<MetricSet> cycles(int windows) { return cycles_.take(std::min(windows, c_.periods)); }

 private:
  const PedalCrankConfig& c_;
  TraceRecorder& trace_;
  CrankWorld& world_;
  const PedalController* arm_[2];
  WindowMetrics cycles_;
  WindowStats error_[2];
  WindowStats speed_;
  std::int64_t contact_ticks_[2] = {0, 0};
  std::int64_t ticks_ = 0;
  int col_[2][9];
  int col_angle_, col_speed_;
};

// The overall metrics over the last periods, from the per-period ones.
void fill_overall(const PedalCrankConfig& c, const std::vector<MetricSet>& cycles, double omega,
                  MetricSet& m) {
  const int n = std::min<int>(c.last_periods, static_cast<int>(cycles.size()));
  if (n == 0) return;
  double squares[2] = {0.0, 0.0};
  double contact[2] = {0.0, 0.0};
  double speed = 0.0;
  double ripple = 0.0;
  for (int i = static_cast<int>(cycles.size()) - n; i < static_cast<int>(cycles.size()); ++i) {
    const MetricSet& p = cycles[static_cast<std::size_t>(i)];
    for (int a = 0; a < 2; ++a) {
      const double rms = p.get(a == 0 ? "right_force_rms_n" : "left_force_rms_n");
      squares[a] += rms * rms;
      contact[a] += p.get(a == 0 ? "right_contact_fraction" : "left_contact_fraction");
    }
    speed += p.get("crank_speed_rad_s");
    ripple += p.get("crank_speed_ripple_rad_s");
  }
  m.set("right_force_rms_n", std::sqrt(squares[0] / n));
  m.set("left_force_rms_n", std::sqrt(squares[1] / n));
  m.set("force_rms_n", std::sqrt((squares[0] + squares[1]) / (2 * n)));
  m.set("right_contact_fraction", contact[0] / n);
  m.set("left_contact_fraction", contact[1] / n);
  m.set("contact_fraction", std::min(contact[0], contact[1]) / n);
  m.set("crank_speed_rad_s", speed / n);
  m.set("crank_speed_ripple_rad_s", ripple / n);
  m.set("crank_speed_error", std::abs(speed / n - omega) / omega);
  double lost = 0.0;
  for (const MetricSet& p : cycles) {
    if (p.get("right_contact_fraction") < c.goal_contact_fraction ||
        p.get("left_contact_fraction") < c.goal_contact_fraction) {
      lost += 1.0;
    }
  }
  m.set("periods_contact_lost", lost);
}

class PedalCrankTask final : public BoundTask<PedalCrankConfig> {
 public:
  PedalCrankTask()
      : BoundTask("pedal-crank",
                  "ARMAR-III's two arms (or two LWRs) turn a crank by pushing its pedals in "
                  "counter-phase, contact by force only, each under its own periodic DMP with "
                  "feedback or RC feed-forward coupling (P2 IV-A)",
                  choice_names(kControllers), make_binding()) {}

  TaskResult run_config(const PedalCrankConfig& c, std::string_view controller,
                        TaskContext& context) const override {
    const Controller kind = choice_value(kControllers, controller);
    const EpisodeClock base = c.world.periodic_clock(c.frequency_hz, c.periods, "crank period");
    EpisodeClock clock = base;
    const double dt_s = clock.control_dt_s();
    const double omega = 2.0 * std::numbers::pi * c.frequency_hz;
    const int samples = static_cast<int>(clock.ticks_per_window);
    if (c.force_amplitude_n > c.force_mean_n) {
      throw InputError("force.amplitude_n = " + format_double(c.force_amplitude_n) +
                       " must be at most force.mean_n = " + format_double(c.force_mean_n) +
                       ": a paddle can only push its pedal");
    }

    // The hands' start: the robots' start configurations, the TCP orientations kept throughout.
    const std::vector<ArmSpec> specs = arm_specs(c);
    CrankLayout layout;
    std::shared_ptr<const RobotModel> models[2];
    Eigen::Isometry3d X_WB[2];
    Eigen::VectorXd q_start[2];
    Eigen::Vector3d tcp0[2];
    {
      BulletArmsWorld probe(build_scene(scene_spec(c), *context.assets), specs);
      for (int a = 0; a < 2; ++a) {
        models[a] = probe.scene().robot_model(specs[static_cast<std::size_t>(a)].robot);
        X_WB[a] = probe.base_pose(a);
        q_start[a] = start_configuration(c, *models[a]);
        probe.set_robot_configuration(a, q_start[a]);
      }
      for (int a = 0; a < 2; ++a) {
        const Eigen::Isometry3d X_WTcp = probe.tcp_pose(a);
        tcp0[a] = X_WTcp.translation();
        layout.R_WT[a] = X_WTcp.linear();
        layout.pedal_y_m[a] = tcp0[a].y();
      }
    }
    // The axle: level with the middle of the hands' start, just ahead of them (at psi = 0 pedal
    // 0 is at the top and pedal 1 at the bottom, both at the axle's x, where the paddles touch
    // them with the hands at their start x).
    const Eigen::Vector3d middle = 0.5 * (tcp0[0] + tcp0[1]);
    layout.centre_W =
        Eigen::Vector3d(middle.x() + c.pedal_radius_m + kFaceAheadM + c.forward_m, 0.0, middle.z());
    refuse_out_of_reach(c, layout, models, X_WB, q_start, specs);

    // The arms start where their paths begin (inverse kinematics from the start configuration).
    Eigen::VectorXd q0[2];
    for (int a = 0; a < 2; ++a) {
      q0[a] = q_start[a];
      const Eigen::Vector3d target = dmp_point(c, layout, a, 0.0);
      reaches(*models[a], specs[static_cast<std::size_t>(a)], X_WB[a], layout.R_WT[a], target,
              q0[a]);
    }
    auto arms_world =
        std::make_unique<BulletArmsWorld>(build_scene(scene_spec(c), *context.assets), specs);
    World& w = arms_world->scene().world();
    BodyHandle paddles[2];
    if (c.robots == Robots::kArmar3) {
      // Both arms are on one robot: its configuration takes each arm's dofs from its own solution.
      Eigen::VectorXd q = q0[0];
      for (const DofIndex dof : models[1]->chain("left_arm").dofs) q[dof.value] = q0[1][dof.value];
      arms_world->set_robot_configuration(0, q);
    } else {
      for (int a = 0; a < 2; ++a) arms_world->set_robot_configuration(a, q0[a]);
    }
    for (int a = 0; a < 2; ++a) {
      // The orientation the hand holds is the one it starts with (the inverse kinematics keeps
      // the start configuration's within its tolerance).
      const Eigen::Isometry3d X_WTcp = arms_world->tcp_pose(a);
      layout.R_WT[a] = X_WTcp.linear();
      const Eigen::Vector3d tcp = X_WTcp.translation();
      Eigen::Isometry3d X_WPaddle = Eigen::Isometry3d::Identity();
      X_WPaddle.translation() = tcp + Eigen::Vector3d(kPaddleGapM + 0.5 * kPaddleThicknessM, 0, 0);
      ContactMaterial material;
      material.friction = 1.0;  // friction coefficients multiply: the pedal's is the pair's
      paddles[a] = w.add_box(std::string(kArmNames[a]) + "_paddle",
                             Eigen::Vector3d(kPaddleThicknessM, kPaddleWidthM, kPaddleHeightM),
                             kPaddleMassKg, X_WPaddle, material);
      const ArmSpec& spec = specs[static_cast<std::size_t>(a)];
      const MultiBodyHandle robot = arms_world->scene().robot(spec.robot);
      const std::string link = hand_link(c, a);
      w.make_grasp(robot, w.multibody(robot).link_index(link), paddles[a]);
    }
    ContactMaterial pedal_material;
    pedal_material.friction = c.pedal_friction;
    pedal_material.contact_stiffness_n_per_m = c.pedal_stiffness_n_per_m;
    pedal_material.contact_damping_n_s_per_m = c.pedal_damping_n_s_per_m;
    const UrdfModel crank_model =
        parse_urdf(crank_urdf(c, layout.pedal_y_m[0] - layout.centre_W.y(),
                              layout.pedal_y_m[1] - layout.centre_W.y()),
                   "pedal-crank's crank");
    Eigen::Isometry3d X_WAxle = Eigen::Isometry3d::Identity();
    X_WAxle.translation() = layout.centre_W;
    const MultiBodyHandle crank =
        w.add_multibody(crank_model, X_WAxle, true, "crank", pedal_material);

    // The crank turns at the DMPs' speed when the hands begin (from rest, pushes along x alone
    // rock it about its top instead of passing the dead points).
    w.multibody(crank).set_joint_velocities(Eigen::VectorXd::Constant(1, omega));

    std::unique_ptr<PedalController> arms[2];
    PeriodicDmpParams dmp_params;
    dmp_params.kernels = c.kernels;
    for (int a = 0; a < 2; ++a) {
      Eigen::MatrixXd demo(samples, 3);
      for (int i = 0; i < samples; ++i) {
        demo.row(i) = dmp_point(c, layout, a, omega * i * dt_s).transpose();
      }
      arms[a] = std::make_unique<PedalController>(
          c, kind, a, fit_periodic_dmp(dmp_params, demo, dt_s, omega), layout.R_WT[a], dt_s);
    }
    CrankWorld world(std::move(arms_world), c, crank, paddles, context.streams[RngStream::kNoise]);
    PedalHooks hooks(c, context.trace, world, *arms[0], *arms[1]);
    ArmController* const controllers[] = {arms[0].get(), arms[1].get()};

    TaskResult result;
    result.plant = Plant::kBullet;
    const EpisodeStats stats = run_episode(clock, world, controllers, PeerChannelParams{},
                                           PeerTopology::none(2), hooks, context);
    result.take(stats);
    result.cycles = hooks.cycles(stats.windows);
    fill_overall(c, result.cycles, omega, result.metrics);
    result.metrics.set("omega_rad_per_s", omega);
    if (result.status.is_ok() && !result.cycles.empty()) {
      result.status = check_goals(
          result.metrics,
          {{"contact_fraction", c.goal_contact_fraction, "goal.contact_fraction", false},
           {"crank_speed_error", c.goal_speed_error, "goal.speed_error"}});
    }
    return result;
  }

 private:
  static std::vector<ArmSpec> arm_specs(const PedalCrankConfig& c) {
    if (c.robots == Robots::kArmar3) {
      return {{"armar", "right_arm", "right_wrist"}, {"armar", "left_arm", "left_wrist"}};
    }
    return {{"right", "arm", "right_wrist"}, {"left", "arm", "left_wrist"}};
  }
  static std::string hand_link(const PedalCrankConfig& c, int a) {
    if (c.robots == Robots::kArmar3) return a == 0 ? "right_hand" : "left_hand";
    return "lwr_pad";
  }
  static Eigen::VectorXd start_configuration(const PedalCrankConfig& c, const RobotModel& model) {
    if (c.robots == Robots::kArmar3) {
      // The upper arms swung back and the elbows bent, the hands nearer the body than in the
      // tasks' common start: from there (elbows -0.6) the hands reach no pedal circle of 8 cm,
      // and with the upper arms straight down they lag their commands by 2 cm at the front.
      Eigen::VectorXd q = armar3_start_configuration(model);
      for (const char* side : {"right", "left"}) {
        q[model.dof_index(std::string(side) + "_shoulder1").value] = c.armar_shoulder1_rad;
        q[model.dof_index(std::string(side) + "_elbow").value] = c.armar_elbow_rad;
        q[model.dof_index(std::string(side) + "_shoulder2").value] = 0.1;
      }
      return q;
    }
    Eigen::VectorXd q0(7);
    q0 << 0.0, 0.5, 0.0, -1.4, 0.0, 1.2, 0.0;
    return q0;
  }

  static SceneSpec scene_spec(const PedalCrankConfig& c) {
    SceneSpec spec;
    spec.world.step_s = c.world.physics_dt_s;
    spec.world.solver_iterations = c.world.solver_iterations;
    if (c.robots == Robots::kArmar3) {
      spec.robots.push_back(
          {"armar", "robots/armar3/armar3.urdf", Eigen::Isometry3d::Identity(), true, {}});
      spec.sensors.push_back({"right_wrist", "armar", "right_hand"});
      spec.sensors.push_back({"left_wrist", "armar", "left_hand"});
      return spec;
    }
    for (int a = 0; a < 2; ++a) {
      // Turned about z so that the start configuration reaches along +x of W.
      Eigen::Isometry3d X_WB(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()));
      X_WB.translation() = Eigen::Vector3d(0.0, a == 0 ? -0.3 : 0.3, 0.5);
      spec.robots.push_back({kArmNames[a], "robots/lwr/lwr.urdf", X_WB, true, {}});
      spec.sensors.push_back({std::string(kArmNames[a]) + "_wrist", kArmNames[a], "lwr_pad"});
    }
    return spec;
  }

  // The demonstration of arm a at phase phi: its pedal's circle in z, x with the demonstration's
  // amplitude about the pedal's centre line, touching at phi = 0.
  static Eigen::Vector3d dmp_point(const PedalCrankConfig& c, const CrankLayout& l, int a,
                                   double phase_rad) {
    const Eigen::Vector3d touching = touching_tcp_W(c, l, c.radius_m, a, phase_rad);
    const double angle = phase_rad + (a == 0 ? 0.0 : std::numbers::pi);
    const double centre_x_m = l.centre_W.x() - c.pedal_radius_m - kFaceAheadM;
    return Eigen::Vector3d(centre_x_m + c.x_amplitude_fraction * c.radius_m * std::sin(angle),
                           touching.y(), touching.z());
  }

  // Inverse kinematics of arm a to `target` at orientation R_WT from q (in: start, out: the
  // solution); whether it converged.
  static bool reaches(const RobotModel& model, const ArmSpec& spec, const Eigen::Isometry3d& X_WB,
                      const Eigen::Matrix3d& R_WT, const Eigen::Vector3d& target,
                      Eigen::VectorXd& q) {
    RobotData data(model);
    Eigen::Isometry3d X_WTarget = Eigen::Isometry3d::Identity();
    X_WTarget.linear() = R_WT;
    X_WTarget.translation() = target;
    IkParams ik;
    ik.max_iterations = 200;
    ik.position_tolerance_m = 1e-3;
    ik.orientation_tolerance_rad = 0.15;
    const IkResult r =
        solve_ik(model, data, model.chain(spec.chain), X_WB.inverse() * X_WTarget, ik, q);
    return r.status == IkStatus::kConverged;
  }

  // Every point of both pedals' circles at `radius_m` must be reachable by its hand (the path
  // that keeps contact), else the run is refused naming the largest radius that is.
  static void refuse_out_of_reach(const PedalCrankConfig& c, const CrankLayout& layout,
                                  const std::shared_ptr<const RobotModel> models[2],
                                  const Eigen::Isometry3d X_WB[2], const Eigen::VectorXd q0[2],
                                  const std::vector<ArmSpec>& specs) {
    auto all_reach = [&](double radius_m, std::string* miss) {
      for (int a = 0; a < 2; ++a) {
        Eigen::VectorXd q = q0[a];
        for (int i = 0; i < kReachSamples; ++i) {
          const double psi = 2.0 * std::numbers::pi * i / kReachSamples;
          const Eigen::Vector3d target = touching_tcp_W(c, layout, radius_m, a, psi);
          if (!reaches(*models[a], specs[static_cast<std::size_t>(a)], X_WB[a], layout.R_WT[a],
                       target, q)) {
            if (miss != nullptr) {
              *miss = std::string("the ") + kArmNames[a] + " hand misses its pedal at " +
                      format_double(std::round(psi * 180.0 / std::numbers::pi)) + " degrees";
            }
            return false;
          }
        }
      }
      return true;
    };
    std::string miss;
    if (all_reach(c.radius_m, &miss)) return;
    double lo = 0.0;
    double hi = c.radius_m;
    for (int i = 0; i < 8; ++i) {
      const double mid = 0.5 * (lo + hi);
      (all_reach(mid, nullptr) ? lo : hi) = mid;
    }
    std::ostringstream limit;
    limit.precision(3);
    limit << lo;
    throw InputError(
        "crank.radius_m = " + format_double(c.radius_m) + " is out of reach: " + miss +
        "; at this place the hands follow pedals up to crank.radius_m = " + limit.str() + " m");
  }
};

}  // namespace

std::unique_ptr<Task> make_pedal_crank_task() { return std::make_unique<PedalCrankTask>(); }

}  // namespace tandem
