#pragma once
// Weights, margins and bounds of the multiple-shooting problem (defaults explained in
// docs/ocp.md).
namespace quadnav {

struct OcpOptions {
  /// Weight of the control effort Σ_k ‖u_k − u_hover‖² [1/N²]; 0 is allowed.
  double effort_weight = 1000.0;
  /// Weight of the body-rate regularisation Σ_k ‖ω_k‖² [s²/rad²].
  double rate_weight = 1.0;
  /// Exact L1 penalty on the slack of the soft total-thrust limit [1/N].
  double thrust_penalty = 1000.0;
  /// Sharpness s of the smooth maximum in the obstacle constraint [1/m].
  double obstacle_sharpness = 20.0;
  /// Lower bound of the ellipse-only constraint of obstacles that cannot be flown over [m].
  double tall_obstacle_margin = 0.02;
  /// The box constraint keeps node positions this far inside the walls (beyond the vehicle
  /// radius), so the path between nodes does not bulge through a wall [m].
  double wall_margin = 0.02;
  /// Extra clearance added to the inflation of every obstacle [m].
  double obstacle_margin = 0.0;
  /// |φ|, |θ| ≤ tilt_max [rad].
  double tilt_max = 1.0;
  /// The terminal window holds at every node with t_k ≥ T_t − terminal_margin_steps·T_s.
  int terminal_margin_steps = 5;
  /// The window binds from this node of the plan on (≥ 1; node 0 is the measured state). Node
  /// 1's position is the measured state carried one sample, which the inputs move by a few cm:
  /// bound there, a state a few cm off the last plan made the step before the window opens take
  /// its iteration cap (docs/ocp.md). Open-loop solves from t = 0 are the same either way.
  int terminal_first_node = 2;
  /// Half-width of the terminal window as a fraction of the course tolerance ε.
  double terminal_tolerance_scale = 0.8;
  /// w_T [1/m²] of w_T ‖p_N − r‖², the pull of a horizon that ends before the terminal window
  /// toward the reference r (Nmpc's receding horizon: the guess's position at the horizon's end).
  double terminal_reference_weight = 100.0;
};

}  // namespace quadnav
