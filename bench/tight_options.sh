# Sourced by the bench scripts: tight FLAG prints the solver's own options (FLAG: --riccati,
# --ipopt or --sqp) that set every termination tolerance to 1e-8, as docs/ocp.md's commands do.
tight() {
  local flag=$1
  for k in tol constr_viol_tol dual_inf_tol compl_inf_tol; do printf -- '%s %s=1e-8 ' "$flag" "$k"; done
  [ "$flag" = --sqp ] || printf -- '%s acceptable_iter=0 ' "$flag"
}
