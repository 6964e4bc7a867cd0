// Index bookkeeping of the landing NLP's decision vector, in one place.
//
// Order, interleaved per knot so that the KKT matrix stays banded:
//   [x_0, c_0, ft_0, (q_0), x_1, c_1, ft_1, (q_1), ..., x_{N-2}, c_{N-2}, ft_{N-2}, (q_{N-2}),
//    x_{N-1}]
// x_k: 12 SRBM state entries (p 0..2, Theta 3..5, omega_B 6..8, pdot_W 9..11);
// c_k, ft_k, q_k: 12 entries each, leg-major (3 * leg + axis / joint).
// N = 21 with kinematics: 21 * 12 + 20 * 36 = 972 variables; without: 732.
#pragma once

namespace landkit::solvers {

class NlpLayout {
 public:
  NlpLayout() = default;
  NlpLayout(int num_knots, bool kinematics)
      : num_knots_(num_knots), kinematics_(kinematics), block_(kinematics ? 48 : 36) {}

  int NumKnots() const { return num_knots_; }
  int NumIntervals() const { return num_knots_ - 1; }
  bool Kinematics() const { return kinematics_; }
  int NumVariables() const { return (num_knots_ - 1) * block_ + 12; }

  // First index of x_k (k in 0..N-1); entry i of the state is State(k) + i.
  int State(int k) const { return k * block_; }
  int Position(int k) const { return State(k); }
  int Euler(int k) const { return State(k) + 3; }
  int Omega(int k) const { return State(k) + 6; }
  int Velocity(int k) const { return State(k) + 9; }
  // Interval quantities (k in 0..N-2); `leg` in 0..3, axis / joint in 0..2.
  int Foot(int k, int leg = 0) const { return k * block_ + 12 + 3 * leg; }
  int Force(int k, int leg = 0) const { return k * block_ + 24 + 3 * leg; }
  // Only valid with kinematics.
  int Joint(int k, int leg = 0) const { return k * block_ + 36 + 3 * leg; }

 private:
  int num_knots_ = 0;
  bool kinematics_ = true;
  int block_ = 48;
};

}  // namespace landkit::solvers
