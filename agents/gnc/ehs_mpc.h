/* ehs_mpc.h — C interface of the EHS extension MPC (C++/Eigen adapter,
 * ehs_mpc.cpp), private to ehs_ctrl.c and its tests.
 *
 * Model (the weights: docs/physics.md, "EHS joint control"): the state s = (x, xd)
 * is a double integrator sampled with a zero-order hold of dt,
 *     s_{j+1} = A s_j + B (b_j u_j + d_j),  A = [1 dt; 0 1],  B = [dt^2/2; dt]
 * u_j = F_y [N] is the input, b_j = 1/(m_x dx/dy) [m/s^2 per N] the input
 * gain linearised along the reference (LTV), d_j [m/s^2] a known
 * acceleration (friction at the reference speed).  Cost over H steps:
 *     J = sum_{j=1}^{H-1} dt (w_x ex_j^2 + w_v ev_j^2) + e_H' P e_H
 *       + sum_{j=0}^{H-1} dt w_a (b_j u_j + d_j - a_ref_j)^2
 * with e_j = s_j - (x_ref_j, v_ref_j), subject to |u_j| <= u_max.
 *
 * The QP is solved in the drive acceleration z_j = b_j u_j (a diagonal
 * change of variables, the box stays a box |z_j| <= |b_j| u_max): its
 * Hessian then no longer depends on the stroke position, so it, its
 * inverse and its extreme eigenvalues are computed once in create.
 * Solver: projected gradient with Nesterov acceleration (FISTA, step 1/L,
 * L = largest eigenvalue of the Hessian) and adaptive restart, a fixed
 * iteration budget, warm started from the previous solution shifted by one
 * step or the clipped unconstrained minimiser, whichever is cheaper.
 * No allocation after create.  All functions return 0 or a negative
 * ehs_mpc_err; no C++ exception crosses this interface.
 */
#ifndef SD_EHS_MPC_H
#define SD_EHS_MPC_H

#ifdef __cplusplus
extern "C" {
#endif

/* Return codes: 0 or one of these (negative). */
#define EHS_MPC_ERRNO_MAP(X)                                                  \
  X(EHS_MPC_EINVAL, -1, "bad argument (sizes, non-finite, zero gain)")       \
  X(EHS_MPC_ENOMEM, -2, "out of memory")                                      \
  X(EHS_MPC_ENUMERIC, -3, "Hessian not positive definite")                   \
  X(EHS_MPC_EINTERNAL, -4, "internal error (a C++ exception)")
typedef enum ehs_mpc_err {
  EHS_MPC_OK = 0,
#define EHS_MPC_ENUM_(name, value, text) name = value,
  EHS_MPC_ERRNO_MAP(EHS_MPC_ENUM_)
#undef EHS_MPC_ENUM_
} ehs_mpc_err;
/* Text of a return code; "unknown EHS MPC error" for anything else. */
const char *ehs_mpc_strerror(int r);

typedef struct ehs_mpc ehs_mpc;

typedef struct ehs_mpc_config {
  int horizon;          /* H >= 1 steps */
  int iterations;       /* FISTA iterations per solve (fixed budget), >= 1 */
  double dt;            /* [s] > 0 prediction step */
  double w_x;           /* [1/(m^2 s)] stage weight on the position error */
  double w_v;           /* [s/m^2] stage weight on the velocity error */
  double w_a;           /* [s^3/m^2] weight on the acceleration deviation */
  double p_xx, p_xv, p_vv; /* terminal weight P (positive semidefinite) */
} ehs_mpc_config;

typedef struct ehs_mpc_problem {
  double x0, v0;        /* [m], [m/s] state now */
  const double *x_ref;  /* [H] reference position at steps 1..H */
  const double *v_ref;  /* [H] reference velocity at steps 1..H */
  const double *a_ref;  /* [H] reference acceleration over steps 0..H-1 */
  const double *d;      /* [H] known acceleration over steps 0..H-1 (may be NULL) */
  const double *b;      /* [H] input gain over steps 0..H-1, nonzero */
  double u_max;         /* [N] > 0 */
} ehs_mpc_problem;

typedef struct ehs_mpc_result {
  double u0;            /* [N] first input, |u0| <= u_max */
  double cost;          /* final objective J (>= 0) */
  int iterations;       /* iterations run (the budget) */
} ehs_mpc_result;

int ehs_mpc_create(ehs_mpc **out, const ehs_mpc_config *cfg);
void ehs_mpc_destroy(ehs_mpc *m);
/* Forget the warm start. */
void ehs_mpc_reset(ehs_mpc *m);
/* One solve; no allocation. */
int ehs_mpc_solve(ehs_mpc *m, const ehs_mpc_problem *pb, ehs_mpc_result *res);

/* Introspection of the last solve (tests): the input sequence u[H] of the
 * solution, the unconstrained minimiser (unclipped), and J at any u[H]. */
int ehs_mpc_last_solution(const ehs_mpc *m, double *u);
int ehs_mpc_last_unconstrained(const ehs_mpc *m, double *u);
int ehs_mpc_objective(const ehs_mpc *m, const double *u, double *J);
int ehs_mpc_horizon(const ehs_mpc *m);

/* The solver on its own: min 1/2 x'Hx + g'x subject to lo <= x <= hi, H
 * dense row-major n x n symmetric positive definite.  x: in, the warm start
 * (clipped into the box); out, the solution.  *obj (may be NULL): the
 * objective at x.  Allocates (not for a control loop). */
int ehs_mpc_box_qp(int n, const double *H, const double *g, const double *lo, const double *hi,
                   int iterations, double *x, double *obj);

#ifdef __cplusplus
}
#endif
#endif
