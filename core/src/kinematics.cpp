// Arm forward kinematics, Jacobian and DLS IK (see kinematics.hpp).
#include "heed/core/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace heed::model {
namespace {

constexpr double kProjectorRegularisation = 1e-8;

// LDLᵀ factorisations of A + shift₀·I and A + shift₁·I for one small fixed-size SPD
// matrix A, computed in one interleaved loop: without square roots, and with the two
// chains of divisions overlapping, this is several times faster than two Eigen LLTs
// at 6×6. Allocation-free.
template <int N>
struct PairedLdlt {
  double l[2][N][N];
  double inverse_d[2][N];

  bool compute(const Eigen::Matrix<double, N, N>& a, double shift0, double shift1) {
    const double shift[2] = {shift0, shift1};
    double d[2][N];
    #pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      #pragma GCC unroll 8
      for (int m = 0; m < 2; ++m) {
        double v = a(j, j) + shift[m];
        #pragma GCC unroll 8
        for (int k = 0; k < j; ++k) v -= l[m][j][k] * l[m][j][k] * d[m][k];
        if (!(v > 0.0)) return false;
        d[m][j] = v;
        inverse_d[m][j] = 1.0 / v;
      }
      #pragma GCC unroll 8
      for (int i = j + 1; i < N; ++i) {
        #pragma GCC unroll 8
        for (int m = 0; m < 2; ++m) {
          double v = a(i, j);
          #pragma GCC unroll 8
          for (int k = 0; k < j; ++k) v -= l[m][i][k] * l[m][j][k] * d[m][k];
          l[m][i][j] = v * inverse_d[m][j];
        }
      }
    }
    return true;
  }

  // (A + shift_m·I)⁻¹ b
  Eigen::Matrix<double, N, 1> solve(int m, const Eigen::Matrix<double, N, 1>& b) const {
    Eigen::Matrix<double, N, 1> y;
    #pragma GCC unroll 8
    for (int i = 0; i < N; ++i) {
      double v = b[i];
      #pragma GCC unroll 8
      for (int k = 0; k < i; ++k) v -= l[m][i][k] * y[k];
      y[i] = v;
    }
    #pragma GCC unroll 8
    for (int i = 0; i < N; ++i) y[i] *= inverse_d[m][i];
    #pragma GCC unroll 8
    for (int i = N - 1; i >= 0; --i) {
      double v = y[i];
      #pragma GCC unroll 8
      for (int k = i + 1; k < N; ++k) v -= l[m][k][i] * y[k];
      y[i] = v;
    }
    return y;
  }
};

// Restart postures are drawn from this fraction of each joint's range around its middle.
constexpr double kRestartSpread = 0.8;
// An attempt that has not cut its error to kProgress of its best within
// kStallIterations iterations is abandoned for the next restart.
constexpr double kProgress = 0.98;
constexpr int kStallIterations = 12;

// R ← R · Rot(axis, angle), done on the columns for the unit axes.
template <typename Linear>
void rotate_columns(Linear&& r, int kind, const Eigen::Vector3d& axis, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  switch (kind) {
    case 0: {  // x
      const Eigen::Vector3d c1 = r.col(1), c2 = r.col(2);
      r.col(1) = c * c1 + s * c2;
      r.col(2) = c * c2 - s * c1;
      return;
    }
    case 1: {  // y
      const Eigen::Vector3d c0 = r.col(0), c2 = r.col(2);
      r.col(0) = c * c0 - s * c2;
      r.col(2) = s * c0 + c * c2;
      return;
    }
    case 2: {  // z
      const Eigen::Vector3d c0 = r.col(0), c1 = r.col(1);
      r.col(0) = c * c0 + s * c1;
      r.col(1) = c * c1 - s * c0;
      return;
    }
    default:
      r = r * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  }
}

}  // namespace

ArmKinematics::ArmKinematics(const RobotModel& model)
    : tip_link_(model.tip_link()),
      lower_(model.lower_limits()),
      upper_(model.upper_limits()),
      rest_(model.rest_posture()) {
  const auto& arm = model.arm_joints();
  auto arm_index_of = [&](int joint) {
    for (int i = 0; i < kArmDof; ++i)
      if (arm[static_cast<std::size_t>(i)] == joint) return i;
    return -1;
  };
  int anchor_link = model.root_link();
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& j = model.joint(arm[static_cast<std::size_t>(i)]);
    Eigen::Isometry3d origin = j.origin;
    for (int link = j.parent_link; link != anchor_link;) {
      const Joint& up = model.joint(model.link(link).parent_joint);
      origin = up.origin * origin;
      link = up.parent_link;
    }
    ArmJoint& out = joints_[static_cast<std::size_t>(i)];
    out.origin = origin;
    out.axis = j.axis;
    out.kind = Axis::General;
    out.pure_translation = origin.linear().isIdentity(1e-15);
    const Axis unit[6] = {Axis::X, Axis::Y, Axis::Z, Axis::NegX, Axis::NegY, Axis::NegZ};
    for (int k = 0; k < 6; ++k) {
      Eigen::Vector3d e = Eigen::Vector3d::Unit(k % 3);
      if (k >= 3) e = -e;
      if ((j.axis - e).norm() < 1e-12) out.kind = unit[k];
    }
    anchor_link = j.child_link;
  }

  const auto& gripper = model.gripper_joints();
  links_.resize(model.links().size());
  for (std::size_t l = 0; l < links_.size(); ++l) {
    LinkChain chain;
    Eigen::Isometry3d acc = Eigen::Isometry3d::Identity();
    for (int link = static_cast<int>(l); model.link(link).parent_joint >= 0;) {
      const int ji = model.link(link).parent_joint;
      const Joint& j = model.joint(ji);
      if (const int a = arm_index_of(ji); a >= 0) {
        chain.anchor = a;
        break;
      }
      if (j.type == JointType::Fixed) {
        acc = j.origin * acc;
      } else {
        if (chain.gripper_slot >= 0)
          throw RobotModelError(model.source() + ": link " + model.link(static_cast<int>(l)).name +
                                " is behind more than one gripper joint; heed's kinematics supports one");
        const auto it = std::find(gripper.begin(), gripper.end(), ji);
        chain.gripper_slot = static_cast<int>(it - gripper.begin());
        chain.gripper_axis = j.axis;
        chain.suffix = acc;
        acc = j.origin;
      }
      link = j.parent_link;
    }
    chain.prefix = acc;
    links_[l] = chain;
  }
}

void ArmKinematics::frames(const JointVector& q, ArmFrames& out) const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kArmDof; ++i) {
    const ArmJoint& j = joints_[static_cast<std::size_t>(i)];
    if (j.pure_translation)
      t.translation() += t.linear() * j.origin.translation();
    else
      t = t * j.origin;
    const auto k = static_cast<int>(j.kind);
    const double angle = k >= 3 && k < 6 ? -q[i] : q[i];
    const int axis_kind = k < 6 ? k % 3 : 6;
    rotate_columns(t.linear(), axis_kind, j.axis, angle);
    const auto idx = static_cast<std::size_t>(i);
    out.link[idx] = t;
    out.origin[idx] = t.translation();
    switch (j.kind) {  // the rotation leaves its own axis in place: a column of R for unit axes
      case Axis::X:
        out.axis[idx] = t.linear().col(0);
        break;
      case Axis::Y:
        out.axis[idx] = t.linear().col(1);
        break;
      case Axis::Z:
        out.axis[idx] = t.linear().col(2);
        break;
      case Axis::NegX:
        out.axis[idx] = -t.linear().col(0);
        break;
      case Axis::NegY:
        out.axis[idx] = -t.linear().col(1);
        break;
      case Axis::NegZ:
        out.axis[idx] = -t.linear().col(2);
        break;
      default:
        out.axis[idx] = t.linear() * j.axis;
    }
  }
}

Eigen::Isometry3d ArmKinematics::link_pose(const ArmFrames& f, int link, const GripperVector& gripper) const {
  const LinkChain& c = links_[static_cast<std::size_t>(link)];
  Eigen::Isometry3d t = c.anchor < 0 ? c.prefix : f.link[static_cast<std::size_t>(c.anchor)] * c.prefix;
  if (c.gripper_slot >= 0) {
    t.translation() += t.linear() * (c.gripper_axis * gripper[c.gripper_slot]);
    t = t * c.suffix;
  }
  return t;
}

Eigen::Isometry3d ArmKinematics::link_pose(const JointVector& q, int link, const GripperVector& gripper) const {
  ArmFrames f;
  frames(q, f);
  return link_pose(f, link, gripper);
}

Eigen::Isometry3d ArmKinematics::tcp_pose(const JointVector& q) const { return link_pose(q, tip_link_); }

ArmJacobian ArmKinematics::jacobian(const ArmFrames& f, int link, const Eigen::Vector3d& point) const {
  const LinkChain& c = links_[static_cast<std::size_t>(link)];
  const Eigen::Vector3d p = link_pose(f, link) * point;
  ArmJacobian j = ArmJacobian::Zero();
  for (int i = 0; i <= c.anchor; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    j.col(i).head<3>() = f.axis[idx].cross(p - f.origin[idx]);
    j.col(i).tail<3>() = f.axis[idx];
  }
  return j;
}

ArmJacobian ArmKinematics::jacobian(const JointVector& q, int link, const Eigen::Vector3d& point) const {
  ArmFrames f;
  frames(q, f);
  return jacobian(f, link, point);
}

bool ArmKinematics::within_limits(const JointVector& q, double tolerance) const {
  return ((q - lower_).array() >= -tolerance).all() && ((upper_ - q).array() >= -tolerance).all();
}

template <int Rows>
IkResult ArmKinematics::solve(const Eigen::Isometry3d& target, const JointVector& seed, const IkOptions& o) const {
  using Vec = Eigen::Matrix<double, Rows, 1>;
  using Jac = Eigen::Matrix<double, Rows, kArmDof>;
  using Square = Eigen::Matrix<double, Rows, Rows>;
  const int link = o.link < 0 ? tip_link_ : o.link;
  const int anchor = links_[static_cast<std::size_t>(link)].anchor;
  const JointVector& rest = o.rest ? *o.rest : rest_;
  const Eigen::Matrix3d target_rotation = target.linear();

  IkResult best;
  best.position_error = std::numeric_limits<double>::infinity();
  ArmFrames f;
  int total_iterations = 0;
  std::uint64_t random_state = 0x9E3779B97F4A7C15ull;  // restarts are deterministic
  for (int attempt = 0; attempt <= o.restarts && !best.converged; ++attempt) {
    JointVector q;
    if (attempt == 0) {
      q = clamp(seed);
    } else {
      for (int i = 0; i < kArmDof; ++i) {
        random_state ^= random_state << 13;
        random_state ^= random_state >> 7;
        random_state ^= random_state << 17;
        const double u = static_cast<double>(random_state >> 11) * 0x1.0p-53;
        const double mid = 0.5 * (lower_[i] + upper_[i]), half = 0.5 * (upper_[i] - lower_[i]);
        q[i] = mid + kRestartSpread * half * (2.0 * u - 1.0);
      }
    }
    double attempt_best = std::numeric_limits<double>::infinity();
    int last_progress = 0;
    for (int it = 0;; ++it) {
      frames(q, f);
      const Eigen::Isometry3d t = link_pose(f, link);
      const Eigen::Vector3d reached = t * o.point;
      const Eigen::Vector3d e_p = target.translation() - reached;
      Vec e;
      e.template head<3>() = e_p;
      double orientation_error = 0.0;
      if constexpr (Rows == 6) {
        const Eigen::AngleAxisd aa(target_rotation * t.linear().transpose());
        orientation_error = std::abs(aa.angle());
        e.template tail<3>() = o.orientation_weight * aa.angle() * aa.axis();
      }
      const double position_error = e_p.norm();
      const bool converged = position_error <= o.position_tolerance && orientation_error <= o.orientation_tolerance;
      if (converged || position_error + o.orientation_weight * orientation_error <
                           best.position_error + o.orientation_weight * best.orientation_error) {
        best.q = q;
        best.position_error = position_error;
        best.orientation_error = orientation_error;
        best.iterations = total_iterations + it;
        best.converged = converged;
      }
      const double combined = position_error + o.orientation_weight * orientation_error;
      if (combined < kProgress * attempt_best) {
        attempt_best = combined;
        last_progress = it;
      }
      const bool stalled = o.restarts > attempt && it - last_progress > kStallIterations;
      if (converged || stalled || it >= o.max_iterations) {
        total_iterations += it;
        break;
      }

      Jac jac;
      ArmJacobian full = ArmJacobian::Zero();
      for (int i = 0; i <= anchor; ++i) {
        const auto idx = static_cast<std::size_t>(i);
        full.col(i).head<3>() = f.axis[idx].cross(reached - f.origin[idx]);
        full.col(i).tail<3>() = f.axis[idx];
      }
      jac.template topRows<3>() = full.template topRows<3>();
      if constexpr (Rows == 6) jac.template bottomRows<3>() = o.orientation_weight * full.template bottomRows<3>();
      const double lambda2 = o.damping * o.damping + o.error_damping * e.squaredNorm();

      JointVector active = JointVector::Ones();
      JointVector dq = JointVector::Zero();
      for (int pass = 0; pass < kArmDof; ++pass) {
        if (pass > 0) jac = jac * active.asDiagonal();  // drop the columns of joints held at a limit
        const Square jjt = jac * jac.transpose();
        PairedLdlt<Rows> ldlt;  // 0: damped (primary task), 1: almost undamped (projector)
        if (!ldlt.compute(jjt, lambda2, kProjectorRegularisation)) {  // cannot happen: keep q
          dq.setZero();
          break;
        }
        dq = jac.transpose() * ldlt.solve(0, e);
        if (o.nullspace_gain > 0.0) {
          // The secondary task goes through an (almost) undamped projector: the damped
          // one leaks into the task space and would stall the primary task short of
          // the tolerance.
          const JointVector secondary = o.nullspace_gain * active.cwiseProduct(rest - q);
          dq += secondary - jac.transpose() * ldlt.solve(1, jac * secondary);
        }
        const double largest = dq.cwiseAbs().maxCoeff();
        if (largest > o.max_step) dq *= o.max_step / largest;
        bool changed = false;
        for (int i = 0; i < kArmDof; ++i) {
          if (active[i] == 0.0) continue;
          const double next = q[i] + dq[i];
          if ((next > upper_[i] && dq[i] > 0.0) || (next < lower_[i] && dq[i] < 0.0)) {
            // Only drop a joint that already sits at its limit; others are clamped below.
            if (q[i] >= upper_[i] - 1e-9 || q[i] <= lower_[i] + 1e-9) {
              active[i] = 0.0;
              changed = true;
            }
          }
        }
        if (!changed) break;
      }
      q = clamp(q + dq);
    }
  }
  return best;
}

IkResult ArmKinematics::solve_position(const Eigen::Vector3d& target, const JointVector& seed,
                                       const IkOptions& options) const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = target;
  return solve<3>(t, seed, options);
}

IkResult ArmKinematics::solve_pose(const Eigen::Isometry3d& target, const JointVector& seed,
                                   const IkOptions& options) const {
  return solve<6>(target, seed, options);
}

}  // namespace heed::model
