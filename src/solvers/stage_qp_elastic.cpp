#include "quadnav/solvers/stage_qp.hpp"

// The stage QP's elastic mode (QpOptions::elastic_weight): each row side's Newton step with its
// elastic variable eliminated. The other elastic terms sit beside their hard counterparts in
// stage_qp.cpp.
namespace quadnav {

// Elastic mode, with y = ρ − z the elastic variable's multiplier: a side's Newton step is
//   Δz = W (Q − a_jᵀΔw),  W = 1/(t/z + s/y),
//   Q = (σμ − Δt_a Δz_a)/z − t − [(σμ + Δs_a Δz_a)/y − s] − r_p,
// Δt = (σμ − Δt_a Δz_a)/z − t − (t/z) Δz and Δs = (σμ + Δs_a Δz_a)/y − s + (s/y) Δz (an upper
// side's a is −a_j; no corrector terms in the affine step or without the corrector). Q goes to
// dsl/dsu here (scratch until recoverElastic() overwrites it with Δs).
void StageQpSolver::elasticTerms(Ineq& q, int n, double sigma_mu, bool corrector) {
  auto side = [&](const Eigen::ArrayXd& on, const Eigen::ArrayXd& t, const Eigen::ArrayXd& z,
                  const Eigen::ArrayXd& j, const Eigen::ArrayXd& sv, const Eigen::ArrayXd& rp,
                  const Eigen::ArrayXd& at, const Eigen::ArrayXd& as, const Eigen::ArrayXd& az,
                  Eigen::ArrayXd& out) {
    const auto y = rho_ - z.head(n);
    if (corrector)
      out.head(n) =
          on.head(n) *
          ((sigma_mu - at.head(n) * az.head(n)) * j.head(n) - t.head(n) -
           ((sigma_mu + as.head(n) * az.head(n)) / y - sv.head(n)) * q.soft.head(n) - rp.head(n));
    else
      out.head(n) = on.head(n) * (sigma_mu * j.head(n) - t.head(n) -
                                  (sigma_mu / y - sv.head(n)) * q.soft.head(n) - rp.head(n));
  };
  side(q.lon, q.tl, q.zl, q.jl, q.sl, q.rpl, q.atl, q.asl, q.azl, q.dsl);
  side(q.uon, q.tu, q.zu, q.ju, q.su, q.rpu, q.atu, q.asu, q.azu, q.dsu);
}

void StageQpSolver::recoverElastic(Ineq& q, int n, bool affine, double sigma_mu, bool corrector) {
  const double sm = affine ? 0.0 : sigma_mu;
  elasticTerms(q, n, sm, !affine && corrector);
  auto side = [&](const Eigen::ArrayXd& on, double sign, const Eigen::ArrayXd& t,
                  const Eigen::ArrayXd& z, const Eigen::ArrayXd& j, const Eigen::ArrayXd& sv,
                  const Eigen::ArrayXd& w, Eigen::ArrayXd& ds, Eigen::ArrayXd& dt,
                  Eigen::ArrayXd& dz, const Eigen::ArrayXd& at, const Eigen::ArrayXd& as,
                  const Eigen::ArrayXd& az) {
    // The affine step's products enter the corrected step only (in the affine pass at and az
    // are its outputs, not read).
    const double c = !affine && corrector ? 1.0 : 0.0;
    const auto y = rho_ - z.head(n);
    const auto ct = c * at.head(n) * az.head(n), cs = c * as.head(n) * az.head(n);
    dz.head(n) = on.head(n) * w.head(n) * (ds.head(n) - sign * q.av.head(n));
    if (affine) {
      dt.head(n) = on.head(n) * (sm * j.head(n) - t.head(n) - t.head(n) * j.head(n) * dz.head(n));
      ds.head(n) =
          on.head(n) * q.soft.head(n) * (sm / y - sv.head(n) + sv.head(n) / y * dz.head(n));
    } else {
      dt.head(n) =
          on.head(n) * ((sm - ct) * j.head(n) - t.head(n) - t.head(n) * j.head(n) * dz.head(n));
      ds.head(n) =
          on.head(n) * q.soft.head(n) * ((sm + cs) / y - sv.head(n) + sv.head(n) / y * dz.head(n));
    }
  };
  if (affine) {
    side(q.lon, 1.0, q.tl, q.zl, q.jl, q.sl, q.wl, q.dsl, q.atl, q.azl, q.atl, q.asl, q.azl);
    side(q.uon, -1.0, q.tu, q.zu, q.ju, q.su, q.wu, q.dsu, q.atu, q.azu, q.atu, q.asu, q.azu);
    q.asl.head(n) = q.dsl.head(n);
    q.asu.head(n) = q.dsu.head(n);
  } else {
    side(q.lon, 1.0, q.tl, q.zl, q.jl, q.sl, q.wl, q.dsl, q.dtl, q.dzl, q.atl, q.asl, q.azl);
    side(q.uon, -1.0, q.tu, q.zu, q.ju, q.su, q.wu, q.dsu, q.dtu, q.dzu, q.atu, q.asu, q.azu);
  }
}

}  // namespace quadnav
