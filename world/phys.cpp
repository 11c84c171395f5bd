/* phys.cpp — Bullet (double precision) multibody adapter behind phys.h.
 *
 * Frames.  B: bus frame, origin at the bus geometric centre (DESIGN.md
 * section 3).  P: principal frame of the rigid base, origin at the COM,
 * axes the eigenvectors of I_B.  Bullet's btMultiBody stores only a diagonal
 * base inertia, so the base is built in P; every body keeps q_BP (P -> B)
 * and com_B, and this file converts between the bus frame the callers see and
 * Bullet's base:
 *   q_WP  = q_WB (x) q_BP                  (Bullet stores q_PW = q_WP^-1)
 *   r_com = r + R_WB com_B
 *   v_com = v + w_W x (R_WB com_B)          (rigid body, w_W = R_WB w_B)
 * and back, with v = v_com + w_W x (r - r_com).
 *
 * Determinism: one thread, a fixed creation order, no randomness; the
 * principal axes come from a fixed Jacobi iteration (below), so identical
 * specs give identical bases bit for bit.
 *
 * Exceptions (std::bad_alloc, anything from Bullet) are caught at every
 * extern "C" entry and returned as PHYS_ERR_NOMEM / PHYS_ERR_BULLET.
 */
#include "phys.h"
#include "orbit.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyFixedConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <stdexcept>
#include <vector>

static_assert(sizeof(btScalar) == 8, "swarmdock needs Bullet built with BT_USE_DOUBLE_PRECISION");

namespace {

/* Generalised-velocity clamp.  Bullet's default (100) is applied to every
 * coordinate velocity, base linear velocity included (NOTES.md); ours are
 * metres per second in a swarm-centred frame, so 1e4 is never reached. */
constexpr double kMaxCoordinateVelocity = 1e4;

/* Constraint impulse clamp [N s per step]: far above anything an EHS drive
 * (20 N bar, 0.2 N m joints) or an end stop hit at deployment speeds needs,
 * so the gears and limits are never the weak part. */
constexpr double kMaxConstraintImpulse = 1e3;
/* Position correction of the gear constraints (fraction of the ratio error
 * removed per step, Bullet's m_erp).  The velocity rows are exact to the
 * solver's convergence; this only removes the drift that leaves. */
constexpr double kGearErp = 0.2;
constexpr int kMaxSegments = 16;

/* A link collider that also honours a list of objects it must not touch
 * (a latched pair of end effectors): Bullet's btMultiBodyLinkCollider
 * overrides checkCollideWithOverride for self-collision and so never
 * consults btCollisionObject's own ignore list -- latched tips kept their
 * contact, which fought the latch (a load growing as 1/dt). */
struct LinkCollider : btMultiBodyLinkCollider {
  std::vector<const btCollisionObject *> ignore;
  LinkCollider(btMultiBody *mb, int link) : btMultiBodyLinkCollider(mb, link) {}
  bool checkCollideWithOverride(const btCollisionObject *co) const override {
    for (const btCollisionObject *o : ignore)
      if (o == co) return false;
    return btMultiBodyLinkCollider::checkCollideWithOverride(co);
  }
};

/* The links of one EHS (phys.h, ehs_geom.h).  Link indices into the body's
 * btMultiBody; the extension chain is ext0 .. ext0 + n_ext - 1: k scissor
 * segments then the tip, joint j moving c_j e with c = (1/(2k), 1/k, ...,
 * 1/k, 1/(2k)). */
struct EhsLinks {
  int l3 = -1, l2 = -1, ext0 = -1, n_ext = 0;
  /* The port's J3 link in the multibody in the world (the port's links are
   * a3, a3 + 1 and a3 + 2 .. a3 + 1 + n_ext there, as l3, l2, ext0 .. are
   * in mb): l3 while mb is in the world, its index in Body::red while
   * another port is frozen, -1 while this one is (phys_freeze_port). */
  int a3 = -1;
  double x_folded = 0, x_max = 0;
  double tau3 = 0, tau2 = 0, f_x = 0; /* pending efforts for the next step */
  double w[kMaxSegments + 1] = {};    /* share of f_x on chain joint j (below) */
  btVector3 tip_F{0, 0, 0}, tip_tau{0, 0, 0}; /* pending tip wrench (world), phys_add_tip_wrench */
  bool tip_set = false;
};

/* Bus-frame pose and velocity of a body, from Bullet's base state. */
struct BusState {
  btQuaternion q_WB;
  btVector3 r, v, w_B, r_com, v_com;
};

/* One cubesat: the base is the bus, the EHS are links. */
struct Body {
  std::unique_ptr<btMultiBody> mb;
  std::unique_ptr<btBoxShape> box;             /* bus box, in B */
  std::unique_ptr<btCompoundShape> base_shape; /* the box placed in P */
  std::unique_ptr<LinkCollider> base_col;
  double mass_kg = 0;
  double I_B[3][3] = {};   /* as given */
  btVector3 com_B;         /* [m] */
  btQuaternion q_BP;       /* P -> B */
  btVector3 force_W;       /* pending wrench for the next step */
  btVector3 torque_B;
  std::vector<EhsLinks> ehs;
  std::vector<std::unique_ptr<btCollisionShape>> link_shapes;
  std::vector<std::unique_ptr<LinkCollider>> link_cols;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  /* Frozen ports (phys_freeze_ports): while any port is frozen the cubesat
   * is stepped as `red`, a multibody whose base is the bus with the frozen
   * EHS as one rigid composite (the composite mass properties of their
   * configuration at freezing) and whose links are the other ports' own;
   * `mb` is out of the world and follows red (sync_reduced), so every
   * getter reads mb either way.  With every port frozen red is one rigid
   * body without links (phys_freeze). */
  unsigned frozen_mask = 0;                     /* bit k: port k frozen */
  std::unique_ptr<btMultiBody> red;
  std::unique_ptr<btCompoundShape> red_shape;   /* bus box + frozen ports' parts, in R */
  std::unique_ptr<LinkCollider> red_col;
  std::vector<std::unique_ptr<LinkCollider>> red_link_cols;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> red_constraints;
  std::vector<int> red_child_link; /* mb link of each child of red_shape, -1 the bus box */
  std::vector<int> red_to_mb;      /* mb link of each red link */
  btQuaternion q_RP;       /* mb's base frame P in red's base frame R */
  btVector3 r_RP;          /* [m] mb's base origin (the bus COM) in R */
  std::vector<phys_ehs_spec> specs; /* as given: red's links are built from them */
  btMultiBody &active() { return red ? *red : *mb; }
  const btMultiBody &active() const { return red ? *red : *mb; }
  bool all_frozen() const { return red && !ehs.empty() && frozen_mask == (1u << ehs.size()) - 1u; }
  /* What phys_get_state and phys_get_ehs_state return, kept while the
   * world's state version (phys_world::ver) is the one they were computed
   * at: the world reads every port several times per step (drives,
   * magnets, captures, Sensors, Truth), and each read walked the chain and
   * computed every link's velocity.  Same function of the same state, so
   * bit-identical to recomputing. */
  mutable uint64_t bus_ver = 0, ehs_ver = 0, ehs_v_ver = 0; /* 0: never valid; ehs_v_ver
                                                  for the tips' velocities */
  mutable BusState bus_cache;
  mutable std::vector<phys_ehs_state> ehs_cache;
};

/* Cyclic Jacobi eigen-decomposition of a symmetric 3x3 matrix (Numerical
 * Recipes 11.1 rotations).  V's columns are the eigenvectors, lam the
 * eigenvalues.  A diagonal input is returned untouched (V = identity
 * exactly), and near-diagonal inputs only rotate a little, so the columns stay
 * close to the input axes. */
void jacobi3(const double A_in[3][3], double V[3][3], double lam[3]) {
  double A[3][3];
  std::memcpy(A, A_in, sizeof A);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) V[i][j] = (i == j) ? 1.0 : 0.0;
  static const int P[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int sweep = 0; sweep < 64; sweep++) {
    const double off = std::fabs(A[0][1]) + std::fabs(A[0][2]) + std::fabs(A[1][2]);
    const double diag = std::fabs(A[0][0]) + std::fabs(A[1][1]) + std::fabs(A[2][2]);
    if (off == 0.0 || off <= 1e-18 * diag) break;
    for (const auto &pq : P) {
      const int p = pq[0], q = pq[1];
      const double apq = A[p][q];
      if (apq == 0.0) continue;
      const double theta = (A[q][q] - A[p][p]) / (2.0 * apq);
      double t;
      if (std::fabs(theta) > 1e150)
        t = 0.5 / theta;
      else
        t = (theta >= 0.0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
      const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
      /* A <- J^T A J, V <- V J with J = identity except
       * J[p][p] = J[q][q] = c, J[p][q] = s, J[q][p] = -s. */
      for (int k = 0; k < 3; k++) { /* columns: A J */
        const double akp = A[k][p], akq = A[k][q];
        A[k][p] = c * akp - s * akq;
        A[k][q] = s * akp + c * akq;
      }
      for (int k = 0; k < 3; k++) { /* rows: J^T (A J) */
        const double apk = A[p][k], aqk = A[q][k];
        A[p][k] = c * apk - s * aqk;
        A[q][k] = s * apk + c * aqk;
      }
      A[p][q] = A[q][p] = 0.0;
      for (int k = 0; k < 3; k++) {
        const double vkp = V[k][p], vkq = V[k][q];
        V[k][p] = c * vkp - s * vkq;
        V[k][q] = s * vkp + c * vkq;
      }
    }
  }
  for (int i = 0; i < 3; i++) lam[i] = A[i][i];
}

/* Canonical principal frame: assign the eigenvectors to the bus axes they are
 * closest to (the permutation maximising sum |V(i, perm i)|, first one on a
 * tie), make V(0,0), V(1,1) >= 0 and the frame right-handed (flip column 2).
 * Same input, same frame; a diagonal tensor gives P = B exactly.  This plays
 * the role of "sort the eigenvalues" while keeping q_BP near identity. */
void canonical_axes(double V[3][3], double lam[3]) {
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  int best = 0;
  double best_score = -1.0;
  for (int k = 0; k < 6; k++) {
    double score = 0.0;
    for (int i = 0; i < 3; i++) score += std::fabs(V[i][perms[k][i]]);
    if (score > best_score) {
      best_score = score;
      best = k;
    }
  }
  double W[3][3], l[3];
  for (int i = 0; i < 3; i++) {
    const int src = perms[best][i];
    l[i] = lam[src];
    for (int r = 0; r < 3; r++) W[r][i] = V[r][src];
  }
  for (int i = 0; i < 2; i++)
    if (W[i][i] < 0.0)
      for (int r = 0; r < 3; r++) W[r][i] = -W[r][i];
  const double det = W[0][0] * (W[1][1] * W[2][2] - W[1][2] * W[2][1]) -
                     W[0][1] * (W[1][0] * W[2][2] - W[1][2] * W[2][0]) +
                     W[0][2] * (W[1][0] * W[2][1] - W[1][1] * W[2][0]);
  if (det < 0.0)
    for (int r = 0; r < 3; r++) W[r][2] = -W[r][2];
  std::memcpy(V, W, sizeof W);
  std::memcpy(lam, l, sizeof l);
}

bool finite3(const double v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

btVector3 to_bt(const double v[3]) { return btVector3(v[0], v[1], v[2]); }

void from_bt(const btVector3 &v, double out[3]) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}

/* Scalar-first (w, x, y, z) <-> btQuaternion(x, y, z, w). */
btQuaternion quat_to_bt(const double q[4]) { return btQuaternion(q[1], q[2], q[3], q[0]); }

void quat_from_bt(const btQuaternion &q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}


/* ---- EHS links ----------------------------------------------------------- */

/* Folded box edges in mount axes (x_M out of the face, y_M, z_M): DESIGN.md
 * section 3 (0.200 x 0.12251 x 0.44454 m).  phys_ehs_spec carries no box
 * size; these only shape the housing/head inertia and colliders. */
constexpr double kEhsBox_M[3] = {0.200, 0.12251, 0.44454};
/* Scissor link length 2 L_L (ehs_geom.h, 0.44 m) and a nominal 5 mm radius:
 * the slender-rod inertia of a segment.  Folded, the links lie across the
 * boom along z_M (they fit the 0.44454 m box edge), so the rods point along
 * z_M; deployed, the segments' spread along d (parallel-axis terms) carries
 * the boom's inertia, the rods' own orientation matters little. */
constexpr double kLinkLength = 0.44;
constexpr double kRodRadius = 0.005;
constexpr double kTipEdge = 0.10; /* end effector: a 10 cm cube behind its contact face */
/* With contacts on (phys_set_contacts) every collider collides with every
 * other cubesat's (its own are excluded by the multibody's self-collision
 * flag); off, the mask is 0 and nothing touches. */

bool finite_pos(double x) { return std::isfinite(x) && x > 0.0; }

bool valid_ehs(const phys_ehs_spec &e) {
  if (!finite3(e.C_B)) return false;
  for (int i = 0; i < 3; i++)
    if (!finite3(e.R_BM[i])) return false;
  /* orthonormal and right-handed */
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) {
      double d = 0.0;
      for (int r = 0; r < 3; r++) d += e.R_BM[r][a] * e.R_BM[r][b];
      if (std::fabs(d - (a == b ? 1.0 : 0.0)) > 1e-9) return false;
    }
  const double (*R)[3] = e.R_BM;
  const double det = R[0][0] * (R[1][1] * R[2][2] - R[1][2] * R[2][1]) -
                     R[0][1] * (R[1][0] * R[2][2] - R[1][2] * R[2][0]) +
                     R[0][2] * (R[1][0] * R[2][1] - R[1][1] * R[2][0]);
  if (!(det > 0.0)) return false;
  if (!finite_pos(e.m_housing) || !finite_pos(e.m_head) || !finite_pos(e.m_links) ||
      !finite_pos(e.m_tip))
    return false;
  if (!finite_pos(e.x_folded) || !std::isfinite(e.x_max) || !(e.x_max > e.x_folded)) return false;
  if (!std::isfinite(e.L_E) || e.L_E < 0.0) return false;
  if (e.segments < 1 || e.segments > kMaxSegments) return false;
  const double lim[6] = {e.q3_min, e.q3_max, e.q2_min, e.q2_max, e.q3, e.q2};
  for (double v : lim)
    if (!std::isfinite(v)) return false;
  if (!(e.q3_min < e.q3_max) || !(e.q2_min < e.q2_max)) return false;
  if (e.q3 < e.q3_min || e.q3 > e.q3_max || e.q2 < e.q2_min || e.q2 > e.q2_max) return false;
  if (!std::isfinite(e.x) || e.x < e.x_folded || e.x > e.x_max) return false;
  return true;
}

/* Uniform cuboid of mass m, edges a (x) b (y) c (z), about its centre. */
btVector3 cuboid_inertia(double m, const double edge[3]) {
  const double a2 = edge[0] * edge[0], b2 = edge[1] * edge[1], c2 = edge[2] * edge[2];
  return btVector3(m / 12.0 * (b2 + c2), m / 12.0 * (a2 + c2), m / 12.0 * (a2 + b2));
}

/* Extension chain coefficients: joint j (0..k) moves c_j e, segment l
 * (1..k) moves r_l e = (l - 1/2)/k e, the tip r = 1. */
double chain_c(int j, int k) { return (j == 0 || j == k) ? 0.5 / k : 1.0 / k; }
double seg_r(int l, int k) { return (l - 0.5) / k; }

BusState bus_state(const Body &b) {
  const btMultiBody &mb = *b.mb;
  BusState s;
  /* m_baseQuat is q_PW; q_WB = q_WP (x) q_BP^-1 = (q_BP (x) q_PW)^-1. */
  s.q_WB = (b.q_BP * mb.getWorldToBaseRot()).inverse();
  s.r_com = mb.getBasePos();
  s.v_com = mb.getBaseVel();
  const btVector3 w_W = mb.getBaseOmega();
  const btVector3 com_W = quatRotate(s.q_WB, b.com_B);
  s.r = s.r_com - com_W;
  s.v = s.v_com - w_W.cross(com_W);
  s.w_B = quatRotate(s.q_WB.inverse(), w_W);
  return s;
}


/* The links of one EHS on m from link l3 on (J3, J2, the extension chain),
 * J3's parent the base: q_MA rotates the base frame's vectors into the
 * mount frame M, C_A is the box centre C from the base COM in base axes. */
void setup_port_links(btMultiBody &m, int l3, const phys_ehs_spec &es, const btQuaternion &q_MA,
                      const btVector3 &C_A) {
  const int nk = es.segments;
  const btVector3 zero(0, 0, 0), ex(1, 0, 0), ez(0, 0, 1);
  const btQuaternion id = btQuaternion::getIdentity();
  const int l2 = l3 + 1, ext0 = l3 + 2, n_ext = nk + 1;
  m.setupRevolute(l3, es.m_housing, cuboid_inertia(es.m_housing, kEhsBox_M), -1, q_MA, ex, C_A,
                  zero, true);
  m.setupRevolute(l2, es.m_head, cuboid_inertia(es.m_head, kEhsBox_M), l3, id, ez, zero, zero, true);
  const double m_s = es.m_links / nk;
  const double I_perp = m_s * kLinkLength * kLinkLength / 12.0;
  const btVector3 I_rod(I_perp, I_perp, 0.5 * m_s * kRodRadius * kRodRadius);
  const double I_tip = es.m_tip * kTipEdge * kTipEdge / 6.0;
  for (int j = 0; j < n_ext; j++) {
    const bool tip = j == nk;
    const int parent = j == 0 ? l2 : ext0 + j - 1;
    /* offset from the parent COM to this COM at e = 0, along d */
    const double off = j == 0 ? (0.5 / nk - 0.5) * es.x_folded : (tip ? 0.5 / nk : 1.0 / nk) * es.x_folded;
    m.setupPrismatic(ext0 + j, tip ? es.m_tip : m_s, tip ? btVector3(I_tip, I_tip, I_tip) : I_rod,
                     parent, id, ex, btVector3(off, 0, 0), zero, true);
  }
}

/* The mount frame of es from the base frame P of b (q_MP) and its box
 * centre from the bus COM in P axes (C_P). */
void port_mount(const Body &b, const phys_ehs_spec &es, btQuaternion *q_MP, btVector3 *C_P) {
  const btMatrix3x3 R_BM(es.R_BM[0][0], es.R_BM[0][1], es.R_BM[0][2], es.R_BM[1][0], es.R_BM[1][1],
                         es.R_BM[1][2], es.R_BM[2][0], es.R_BM[2][1], es.R_BM[2][2]);
  btQuaternion q_BM;
  R_BM.getRotation(q_BM);
  q_BM.normalize();
  *q_MP = q_BM.inverse() * b.q_BP;
  *C_P = quatRotate(b.q_BP.inverse(), to_bt(es.C_B) - b.com_B);
}

/* Links of every EHS of `b` (phys.h).  Per EHS, in this order:
 *   J3  revolute about x_M through C, mass m_housing at C;
 *   J2  revolute about the J3-rotated z_M through C, mass m_head at C;
 *   k segments (m_links / k each) and the tip (m_tip), a chain of prismatic
 *       joints along the boom axis d (x of the J2 link frame).
 * Every EHS link frame has the mount axes M at zero joint angles (link 0's
 * rotParentToThis is q_MP = q_MB q_BP), so the inertias below are diagonal
 * in their link frames.  At e = 0 segment l's COM is at
 * C + ((l - 1/2)/k - 1/2) x_folded d and the tip's at C + x_folded/2 d;
 * the chain offsets between consecutive COMs are x_folded/(2k) (head ->
 * segment 1: C + (1/(2k) - 1/2) x_folded d, measured from C), x_folded/k,
 * ..., x_folded/(2k) (segment k -> tip), and the joint coordinates move by
 * c e with c = (1/(2k), 1/k, ..., 1/k, 1/(2k)), so segment l moves
 * (l - 1/2)/k e and the tip e (the gears below keep those ratios).
 *
 * Inertias (documented choice): housing and head are uniform cuboids of the
 * folded box (kEhsBox_M) with their masses; segments slender rods of length
 * 2 L_L along z_M; the tip a 10 cm cube.  Folded, their sum with the
 * parallel-axis terms is close to the uniform 2.41 kg box of
 * veh_mass_properties (test ehs_folded_is_rigid reports the difference). */
void setup_ehs_links(Body &b, const phys_body_spec &spec) {
  btMultiBody &mb = *b.mb;
  int link = 0;
  for (int k = 0; k < spec.n_ehs; k++) {
    const phys_ehs_spec &es = spec.ehs[k];
    const int nk = es.segments;
    btQuaternion q_MP;
    btVector3 C_P;
    port_mount(b, es, &q_MP, &C_P);

    EhsLinks e;
    e.x_folded = es.x_folded;
    e.x_max = es.x_max;
    e.l3 = link++;
    e.l2 = link++;
    e.ext0 = link;
    e.n_ext = nk + 1;
    e.a3 = e.l3;
    link += e.n_ext;
    setup_port_links(mb, e.l3, es, q_MP, C_P);
    /* Split of the extension force over the chain joints.  The constrained
     * extension has one coordinate e; chain joint j moves c_j e, so joint
     * forces f_j do the virtual work sum_j f_j c_j de, and the generalized
     * force on e is exactly F_x whenever sum_j f_j c_j = F_x.  f_j = F_x for
     * every j would do (sum c_j = 1: the tip pushed off the head), but then
     * the unconstrained step accelerates the tip alone and the gears must
     * carry all the inertia.  Instead f_j = F_x w_j with
     *   w_j = (sum over the links distal of joint j of m_l r_l) / m_x,
     *   m_x = sum_l m_l r_l^2   (the extension's own effective mass),
     * the force each joint must transmit to accelerate its distal links at
     * r_l a: then sum_j w_j c_j = sum_l m_l r_l sum_{j <= l} c_j / m_x
     * = sum_l m_l r_l^2 / m_x = 1 (r_l = sum of the c of its proximal
     * joints), and the free response already nearly satisfies the ratios:
     * the gears only correct the base/head coupling. */
    const double m_s = es.m_links / nk;
    double r[kMaxSegments + 1], m[kMaxSegments + 1], m_x = 0.0;
    for (int l = 0; l < e.n_ext; l++) {
      r[l] = l == nk ? 1.0 : seg_r(l + 1, nk);
      m[l] = l == nk ? es.m_tip : m_s;
      m_x += m[l] * r[l] * r[l];
    }
    for (int j = 0; j < e.n_ext; j++) {
      double acc = 0.0;
      for (int l = j; l < e.n_ext; l++) acc += m[l] * r[l];
      e.w[j] = acc / m_x;
    }
    b.ehs.push_back(e);
  }
  /* Bullet's per-link damping/friction fields are unused (NOTES.md): keep
   * them zero; friction is applied by ehs_act. */
  for (int i = 0; i < mb.getNumLinks(); i++) {
    mb.getLink(i).m_jointDamping = 0;
    mb.getLink(i).m_jointFriction = 0;
  }
}

/* One collider per link, mask 0 (never in contact until contacts arrive). */
/* Link i's frame in world (its COM and axes). */
btTransform link_world_transform(const btMultiBody &mb, int i) {
  btTransform tr;
  tr.setIdentity();
  tr.setOrigin(mb.localPosToWorld(i, btVector3(0, 0, 0)));
  btMatrix3x3 R;
  for (int c = 0; c < 3; c++) {
    btVector3 ax(0, 0, 0);
    ax[c] = 1.0;
    const btVector3 col = mb.localDirToWorld(i, ax);
    for (int rr = 0; rr < 3; rr++) R[rr][c] = col[rr];
  }
  tr.setBasis(R);
  return tr;
}

void make_link_colliders(Body &b) {
  btMultiBody &mb = *b.mb;
  const btVector3 half_box(0.5 * kEhsBox_M[0], 0.5 * kEhsBox_M[1], 0.5 * kEhsBox_M[2]);
  b.link_shapes.push_back(std::make_unique<btBoxShape>(half_box));
  btCollisionShape *box = b.link_shapes.back().get();
  b.link_shapes.push_back(
      std::make_unique<btBoxShape>(btVector3(kRodRadius, kRodRadius, 0.5 * kLinkLength)));
  btCollisionShape *rod = b.link_shapes.back().get();
  b.link_shapes.push_back(std::make_unique<btBoxShape>(btVector3(0.5, 0.5, 0.5) * kTipEdge));
  btCollisionShape *cube = b.link_shapes.back().get();
  /* the tip link's origin is the contact point on the boom axis (x of the
   * link frame): the cube sits behind it, its outer face through it, so two
   * end effectors can meet face to face */
  auto tip_shape = std::make_unique<btCompoundShape>(false, 1);
  tip_shape->addChildShape(btTransform(btQuaternion::getIdentity(), btVector3(-0.5 * kTipEdge, 0, 0)),
                           cube);
  btCollisionShape *tip = tip_shape.get();
  b.link_shapes.push_back(std::move(tip_shape));
  for (const EhsLinks &e : b.ehs) {
    for (int i = e.l3; i < e.ext0 + e.n_ext; i++) {
      btCollisionShape *shape = i <= e.l2 ? box : (i == e.ext0 + e.n_ext - 1 ? tip : rod);
      b.link_cols.push_back(std::make_unique<LinkCollider>(&mb, i));
      LinkCollider &lc = *b.link_cols.back();
      lc.setCollisionShape(shape);
      lc.setWorldTransform(link_world_transform(mb, i));
      lc.setActivationState(DISABLE_DEACTIVATION);
      mb.getLink(i).m_collider = &lc;
    }
  }
}

/* Gears between consecutive chain joints (one physical extension DOF) and
 * end stops on the extension, J2 and J3, for the port whose J3 link is l3
 * on m (its links l3, l3 + 1, l3 + 2 .. l3 + 1 + n_ext). */
void make_port_constraints(btMultiBody *mb, int l3, int n_ext, const phys_ehs_spec &es,
                           std::vector<std::unique_ptr<btMultiBodyConstraint>> &out) {
  const btVector3 zero(0, 0, 0);
  const btMatrix3x3 I3 = btMatrix3x3::getIdentity();
  const int l2 = l3 + 1, ext0 = l3 + 2, nk = n_ext - 1;
  for (int j = 1; j < n_ext; j++) {
    /* Bullet's gear row: qd_A + ratio qd_B = 0 (and q_A + ratio q_B -> 0
     * by m_erp); A = joint j, B = joint j - 1: q_j = (c_j / c_{j-1}) q_{j-1}. */
    auto g = std::make_unique<btMultiBodyGearConstraint>(mb, ext0 + j, mb, ext0 + j - 1, zero, zero,
                                                        I3, I3);
    g->setGearRatio(-chain_c(j, nk) / chain_c(j - 1, nk));
    g->setErp(kGearErp);
    g->setMaxAppliedImpulse(kMaxConstraintImpulse);
    out.push_back(std::move(g));
  }
  auto add_limit = [&](int link, double lo, double hi) {
    auto c = std::make_unique<btMultiBodyJointLimitConstraint>(mb, link, lo, hi);
    c->setMaxAppliedImpulse(kMaxConstraintImpulse);
    out.push_back(std::move(c));
  };
  /* The extension's end stops e in [0, x_max - x_folded], on every chain
   * joint (q_j in [0, c_j stroke]): a stop on one joint alone would hold
   * the others only through the chain of gears, and Bullet's iterative
   * solver leaves a static load on such a chain unconverged (a 3 N push
   * into a tip-only stop stretched the k = 4 chain by 0.13 m).  Limit rows
   * exist only while a joint is at its stop, so this costs nothing in
   * free motion. */
  for (int j = 0; j < n_ext; j++) add_limit(ext0 + j, 0.0, chain_c(j, nk) * (es.x_max - es.x_folded));
  add_limit(l2, es.q2_min, es.q2_max);
  add_limit(l3, es.q3_min, es.q3_max);
}

void make_ehs_constraints(Body &b, const phys_body_spec &spec) {
  for (size_t k = 0; k < b.ehs.size(); k++)
    make_port_constraints(b.mb.get(), b.ehs[k].l3, b.ehs[k].n_ext, spec.ehs[k], b.constraints);
}

} // namespace

/* Linear momentum p, angular momentum L about the system COM c, total mass
 * M and the locked inertia about c (I_c) of one multibody, world frame. */
struct Momentum {
  btVector3 p, L, c;
  btMatrix3x3 I_c;
  double M;
};

/* External load on one cubesat over a step: total force and moment about
 * the world origin, both held at the start configuration as Bullet holds
 * them (a mid-step moment arm makes a rotating, pushed body drift by |arm|
 * |F| w dt per step; tests/physics ehs_folded_is_rigid). */
struct Load {
  btVector3 F{0, 0, 0}, M_O{0, 0, 0};
};

/* A rigid latch between two end effectors (phys_latch). */
struct Latch {
  size_t a = 0, b = 0;
  int ka = -1, kb = -1;
  double F_hold = 0.0;                             /* [N] */
  std::unique_ptr<btMultiBodyFixedConstraint> c;   /* null once released */
  btVector3 pivot_b;                               /* in b's tip link frame (a's: its origin) */
  btMatrix3x3 frame_b;                             /* a's tip axes in b's tip link frame */
  double load_N = 0.0, moment_Nm = 0.0;            /* last step */
};

struct phys_world {
  double dt_s;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher;
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world;
  std::vector<std::unique_ptr<Body>> bodies; /* stable addresses for Bullet */
  bool conserve = true;                      /* momentum projection, phys_set_conserve_momentum */
  std::vector<Momentum> after;               /* each body's momentum after the last projected step */
  std::vector<Load> loads;                   /* this step's external loads, per body */
  orbit_params orbit;                        /* model none unless phys_set_orbit */
  int64_t steps = 0;                         /* steps taken: time = steps dt */
  std::vector<Latch> latches;                /* id = index; released ones stay, empty */
  std::vector<phys_contact> contacts;        /* the last step's, phys_contacts */
  int contact_mask = 0;                      /* collision mask of every collider */
  uint64_t ver = 1;                          /* state version: bumped by every change of any
                                                body's pose, twist or joints (Body caches) */

  phys_world(double dt, int iterations)
      : dt_s(dt), dispatcher(&collision_config),
        world(&dispatcher, &broadphase, &solver, &collision_config) {
    world.setGravity(btVector3(0, 0, 0));
    orbit_default_params(&orbit);
    world.getSolverInfo().m_numIterations = iterations;
  }
  ~phys_world() {
    /* Bullet objects reference each other: detach from the world first. */
    for (auto &l : latches)
      if (l.c) world.removeMultiBodyConstraint(l.c.get());
    latches.clear();
    for (auto it = bodies.rbegin(); it != bodies.rend(); ++it) {
      Body &b = **it;
      if (b.red) {
        for (auto &c : b.red_constraints) world.removeMultiBodyConstraint(c.get());
        for (auto &c : b.red_link_cols) world.removeCollisionObject(c.get());
        world.removeCollisionObject(b.red_col.get());
        world.removeMultiBody(b.red.get());
        continue;
      }
      for (auto &c : b.constraints) world.removeMultiBodyConstraint(c.get());
      for (auto &c : b.link_cols) world.removeCollisionObject(c.get());
      if (b.base_col) world.removeCollisionObject(b.base_col.get());
      if (b.mb) world.removeMultiBody(b.mb.get());
    }
    bodies.clear();
  }
  phys_world(const phys_world &) = delete;
  phys_world &operator=(const phys_world &) = delete;
};

extern "C" {

int phys_create(phys_world **out, double dt_s, int solver_iterations) {
  if (!out) return PHYS_ERR_ARG;
  *out = nullptr;
  if (!std::isfinite(dt_s) || dt_s <= 0.0 || solver_iterations < 1) return PHYS_ERR_ARG;
  try {
    *out = new phys_world(dt_s, solver_iterations);
    return PHYS_OK;
  } catch (const std::bad_alloc &) {
    return PHYS_ERR_NOMEM;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

void phys_destroy(phys_world *w) {
  try {
    delete w;
  } catch (...) {
    /* nothing sensible to do while tearing down */
  }
}

static void orbit_half_kick(phys_world *w, Body &b); /* below */

int phys_add_body(phys_world *w, const phys_body_spec *spec) {
  if (!w || !spec) return PHYS_ERR_ARG;
  /* --- validate ---------------------------------------------------------- */
  if (!std::isfinite(spec->mass_kg) || spec->mass_kg <= 0.0) return PHYS_ERR_ARG;
  if (!finite3(spec->com_B) || !finite3(spec->half_extents_B) || !finite3(spec->r) ||
      !finite3(spec->v) || !finite3(spec->w_B))
    return PHYS_ERR_ARG;
  for (int i = 0; i < 3; i++) {
    if (!(spec->half_extents_B[i] > 0.0)) return PHYS_ERR_ARG;
    if (!finite3(spec->I_B[i])) return PHYS_ERR_ARG;
  }
  double tr = spec->I_B[0][0] + spec->I_B[1][1] + spec->I_B[2][2];
  if (!(tr > 0.0)) return PHYS_ERR_ARG;
  for (int i = 0; i < 3; i++)
    for (int j = i + 1; j < 3; j++)
      if (std::fabs(spec->I_B[i][j] - spec->I_B[j][i]) > 1e-12 * tr) return PHYS_ERR_ARG;
  if (spec->n_ehs < 0 || spec->n_ehs > PHYS_MAX_EHS) return PHYS_ERR_ARG;
  for (int k = 0; k < spec->n_ehs; k++)
    if (!valid_ehs(spec->ehs[k])) return PHYS_ERR_ARG;
  const double qn = std::sqrt(spec->q[0] * spec->q[0] + spec->q[1] * spec->q[1] +
                              spec->q[2] * spec->q[2] + spec->q[3] * spec->q[3]);
  if (!std::isfinite(qn) || std::fabs(qn - 1.0) > 1e-6) return PHYS_ERR_ARG;

  /* Symmetrise exactly (upper triangle wins) and diagonalise. */
  double I[3][3], V[3][3], lam[3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) I[i][j] = (j >= i) ? spec->I_B[i][j] : spec->I_B[j][i];
  jacobi3(I, V, lam);
  canonical_axes(V, lam);
  for (int i = 0; i < 3; i++)
    if (!(lam[i] > 0.0)) return PHYS_ERR_ARG; /* not positive definite */

  try {
    auto b = std::make_unique<Body>();
    b->mass_kg = spec->mass_kg;
    std::memcpy(b->I_B, spec->I_B, sizeof b->I_B);
    b->com_B = to_bt(spec->com_B);
    const btMatrix3x3 R_BP(V[0][0], V[0][1], V[0][2], V[1][0], V[1][1], V[1][2], V[2][0], V[2][1],
                           V[2][2]);
    R_BP.getRotation(b->q_BP);
    b->q_BP.normalize();
    b->force_W.setZero();
    b->torque_B.setZero();

    btQuaternion q_WB = quat_to_bt(spec->q);
    q_WB /= qn;
    const btQuaternion q_WP = q_WB * b->q_BP;
    const btVector3 w_W = quatRotate(q_WB, to_bt(spec->w_B));
    const btVector3 com_W = quatRotate(q_WB, b->com_B);

    /* Floating base (the bus alone when there are EHS links); canSleep = false. */
    int n_links = 0;
    for (int k = 0; k < spec->n_ehs; k++) n_links += 2 + spec->ehs[k].segments + 1;
    b->mb = std::make_unique<btMultiBody>(n_links, spec->mass_kg, btVector3(lam[0], lam[1], lam[2]),
                                          false, false);
    btMultiBody &mb = *b->mb;
    if (n_links > 0) setup_ehs_links(*b, *spec);
    mb.finalizeMultiDof();
    for (const EhsLinks &e : b->ehs) {
      /* initial joint positions (validated in [min, max], e in [0, stroke]) */
      const phys_ehs_spec &es = spec->ehs[&e - b->ehs.data()];
      mb.setJointPos(e.l3, es.q3);
      mb.setJointPos(e.l2, es.q2);
      const int kk = e.n_ext - 1;
      for (int j = 0; j < e.n_ext; j++) mb.setJointPos(e.ext0 + j, chain_c(j, kk) * (es.x - es.x_folded));
    }
    mb.setBasePos(to_bt(spec->r) + com_W);
    mb.setWorldToBaseRot(q_WP.inverse());
    mb.setBaseVel(to_bt(spec->v) + w_W.cross(com_W));
    mb.setBaseOmega(w_W);
    mb.setLinearDamping(0.0);
    mb.setAngularDamping(0.0);
    mb.setCanSleep(false);
    mb.setUseGyroTerm(true);
    mb.setMaxCoordinateVelocity(kMaxCoordinateVelocity);
    mb.setHasSelfCollision(false);

    /* Collider: required or joint motors are ignored (NOTES.md).  The bus box
     * is axis-aligned in B and centred on the bus origin, i.e. at
     * -R_PB com_B in P.  Mask 0: it never collides until contacts arrive. */
    b->box = std::make_unique<btBoxShape>(to_bt(spec->half_extents_B));
    b->base_shape = std::make_unique<btCompoundShape>(false, 1);
    const btQuaternion q_PB = b->q_BP.inverse();
    b->base_shape->addChildShape(btTransform(q_PB, quatRotate(q_PB, -b->com_B)), b->box.get());
    b->base_col = std::make_unique<LinkCollider>(&mb, -1);
    LinkCollider &col = *b->base_col;
    col.setCollisionShape(b->base_shape.get());
    col.setWorldTransform(mb.getBaseWorldTransform());
    col.setActivationState(DISABLE_DEACTIVATION);
    mb.setBaseCollider(&col);

    /* Link colliders (required, NOTES.md: without them some multibody
     * constraints are silently dropped), mask 0 like the base; placed at the
     * links' initial poses. */
    if (n_links > 0) make_link_colliders(*b);
    if (n_links > 0) make_ehs_constraints(*b, *spec);
    b->specs.assign(spec->ehs, spec->ehs + spec->n_ehs);
    b->ehs_cache.resize(b->ehs.size());

    w->bodies.push_back(nullptr); /* may throw: before touching the world */
    const int index = (int)(w->bodies.size() - 1); /* colliders know their body (contacts) */
    col.setUserIndex(index);
    for (auto &lc : b->link_cols) lc->setUserIndex(index);
    w->world.addMultiBody(&mb);
    w->world.addCollisionObject(&col, btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &lc : b->link_cols)
      w->world.addCollisionObject(lc.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &c : b->constraints) w->world.addMultiBodyConstraint(c.get());
    w->bodies.back() = std::move(b);
    if (w->orbit.model != ORBIT_NONE) orbit_half_kick(w, *w->bodies.back());
    w->ver++;
    return (int)(w->bodies.size() - 1);
  } catch (const std::bad_alloc &) {
    if (!w->bodies.empty() && !w->bodies.back()) w->bodies.pop_back();
    return PHYS_ERR_NOMEM;
  } catch (...) {
    if (!w->bodies.empty() && !w->bodies.back()) w->bodies.pop_back();
    return PHYS_ERR_BULLET;
  }
}

size_t phys_body_count(const phys_world *w) { return w ? w->bodies.size() : 0; }

int phys_set_wrench(phys_world *w, size_t body, const double force_W[3], const double torque_B[3]) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  static const double zero[3] = {0, 0, 0};
  if (!force_W) force_W = zero;
  if (!torque_B) torque_B = zero;
  if (!finite3(force_W) || !finite3(torque_B)) return PHYS_ERR_ARG;
  Body &b = *w->bodies[body];
  b.force_W = to_bt(force_W);
  b.torque_B = to_bt(torque_B);
  return PHYS_OK;
}

/* Every link frame of mb in world, index 0 the base and i + 1 link i, in
 * one forward pass (what localPosToWorld and localDirToWorld do link by
 * link, walking the chain each time): R_Wi = R_Wp R_pi, r_i = r_p + R_Wi
 * rvec_i (Bullet keeps rvec_i, parent COM to link COM, in the link's
 * frame).  Parents precede children.  Caller arrays of n_links + 1. */
static void link_frames(const btMultiBody &mb, btMatrix3x3 *R, btVector3 *po) {
  R[0] = btMatrix3x3(mb.getWorldToBaseRot().inverse());
  po[0] = mb.getBasePos();
  for (int i = 0; i < mb.getNumLinks(); i++) {
    const int p = mb.getParent(i) + 1;
    R[i + 1] = R[p] * btMatrix3x3(mb.getParentToLocalRot(i).inverse());
    po[i + 1] = po[p] + R[i + 1] * mb.getRVector(i);
  }
}

/* Stack room for the links of one cubesat (base + up to 4 EHS of <= 8). */
constexpr int kStackLinks = 1 + PHYS_MAX_EHS * 8;

/* With `in`, only the base and the links i with in[i] (a composite's mass
 * properties and momentum); without, the whole multibody. */
static Momentum momentum_of(const btMultiBody &mb, const std::vector<char> *in = nullptr) {
  const int n = mb.getNumLinks();
  btVector3 omega[kStackLinks], vel[kStackLinks], pos[kStackLinks];
  btMatrix3x3 rot[kStackLinks];
  std::vector<btVector3> ov, vv, pv;
  std::vector<btMatrix3x3> rv;
  btVector3 *om = omega, *ve = vel, *po = pos;
  btMatrix3x3 *R = rot;
  if (n + 1 > kStackLinks) {
    ov.resize((size_t)n + 1);
    vv.resize((size_t)n + 1);
    pv.resize((size_t)n + 1);
    rv.resize((size_t)n + 1);
    om = ov.data();
    ve = vv.data();
    po = pv.data();
    R = rv.data();
  }
  mb.compTreeLinkVelocities(om, ve); /* in each link's frame, at its COM */
  link_frames(mb, R, po);
  Momentum m;
  m.p.setZero();
  m.L.setZero();
  m.c.setZero();
  m.M = 0.0;
  for (int i = -1; i < n; i++) {
    if (in && i >= 0 && !(*in)[(size_t)i]) continue;
    const double mi = i < 0 ? mb.getBaseMass() : mb.getLinkMass(i);
    m.M += mi;
    m.c += mi * po[i + 1];
  }
  m.c /= m.M;
  m.I_c.setValue(0, 0, 0, 0, 0, 0, 0, 0, 0);
  for (int i = -1; i < n; i++) {
    if (in && i >= 0 && !(*in)[(size_t)i]) continue;
    const size_t k = (size_t)(i + 1);
    const btVector3 &I = i < 0 ? mb.getBaseInertia() : mb.getLinkInertia(i);
    const double mi = i < 0 ? mb.getBaseMass() : mb.getLinkMass(i);
    const btVector3 d = po[k] - m.c;
    const btVector3 v = R[k] * ve[k];
    m.p += mi * v;
    m.L += d.cross(mi * v) + R[k] * btVector3(I.x() * om[k].x(), I.y() * om[k].y(), I.z() * om[k].z());
    /* R diag(I) R^T + m (|d|^2 1 - d d^T) */
    const btMatrix3x3 Il = R[k].scaled(I) * R[k].transpose();
    const double dd = d.dot(d);
    for (int r = 0; r < 3; r++)
      for (int q = 0; q < 3; q++) m.I_c[r][q] += Il[r][q] + mi * ((r == q ? dd : 0.0) - d[r] * d[q]);
  }
  return m;
}

/* Momentum projection.  Bullet integrates the generalized velocities
 * semi-implicitly: p = J(q) u is conserved by the equations but not by the
 * step (each step leaves O(dt^2), a first-order drift overall, ~2e-3 kg m/s
 * in tests/physics' 40 s deployment at 200 Hz).  After each step we restore
 * the momentum the external impulse implies by changing the base twist
 * only (joint rates untouched): a base change (dw, dv) moves every link by
 * dv + dw x (r_i - r_b), so dL = I_c dw and dp = M dv + dw x M (c - r_b).
 * Exact for an isolated multibody; bodies that touch or latch (later)
 * must be projected as one group. */
static Momentum conserve(btMultiBody &mb, const Momentum &m0, const Load &ld, double dt) {
  Momentum m1 = momentum_of(mb);
  const btVector3 rb1 = mb.getBasePos();
  const btVector3 p_target = m0.p + ld.F * dt;
  const btVector3 L_target = m0.L + (ld.M_O - m0.c.cross(ld.F)) * dt;
  const btVector3 dp = p_target - m1.p;
  const btVector3 dL = L_target - m1.L;
  const btVector3 dw = m1.I_c.inverse() * dL;
  const btVector3 dv = (dp - dw.cross(m1.M * (m1.c - rb1))) / m1.M;
  mb.setBaseOmega(mb.getBaseOmega() + dw);
  mb.setBaseVel(mb.getBaseVel() + dv);
  /* positions are untouched, so c and I_c stand; the momentum is now the
   * target (to rounding): the next step's "before" */
  m1.p = p_target;
  m1.L = L_target;
  return m1;
}

int phys_set_conserve_momentum(phys_world *w, int on) {
  if (!w) return PHYS_ERR_ARG;
  w->conserve = on != 0;
  w->after.clear(); /* measured afresh at the next step */
  return PHYS_OK;
}

/* A cubesat with frozen ports: its articulated model follows red.  Base
 * pose and twist from red's base (the frozen joints keep their positions,
 * rates 0), the other ports' joints from their links in red, so every
 * getter reads `mb` whether ports are frozen or not. */
static void sync_reduced(Body &b) {
  const btMultiBody &r = *b.red;
  btMultiBody &mb = *b.mb;
  const btQuaternion q_WR = r.getWorldToBaseRot().inverse();
  const btVector3 pos = r.getBasePos() + quatRotate(q_WR, b.r_RP);
  mb.setWorldToBaseRot((q_WR * b.q_RP).inverse());
  mb.setBasePos(pos);
  const btVector3 om = r.getBaseOmega();
  mb.setBaseOmega(om);
  mb.setBaseVel(r.getBaseVel() + om.cross(pos - r.getBasePos()));
  for (int i = 0; i < r.getNumLinks(); i++) {
    mb.setJointPos(b.red_to_mb[(size_t)i], r.getJointPos(i));
    mb.setJointVel(b.red_to_mb[(size_t)i], r.getJointVel(i));
  }
}

/* The tip link of port e in a model whose J3 link for it is a3. */
static int tip_of(const EhsLinks &e, int a3) { return a3 + 1 + e.n_ext; }

/* The collider of port k's end effector in the model in the world (the
 * port must not be frozen). */
static LinkCollider *tip_collider(Body &b, size_t k) {
  const EhsLinks &e = b.ehs[k];
  return static_cast<LinkCollider *>(b.active().getLink(tip_of(e, e.a3)).m_collider);
}

/* A latch's constraint between the end effectors' links la of A and lb of
 * B, at the relative pose it was made at (the tip link frames are the same
 * physical frames in mb and in red). */
static std::unique_ptr<btMultiBodyFixedConstraint> latch_constraint(btMultiBody *A, int la,
                                                                     btMultiBody *B, int lb,
                                                                     const Latch &l, double dt) {
  auto c = std::make_unique<btMultiBodyFixedConstraint>(A, la, B, lb, btVector3(0, 0, 0), l.pivot_b,
                                                       btMatrix3x3::getIdentity(), l.frame_b);
  c->setMaxAppliedImpulse(l.F_hold * dt);
  return c;
}

static void set_touch(phys_world *w, LinkCollider &a, LinkCollider &b, bool touch); /* below */

/* A reduced model of one cubesat (Body::red) for the frozen ports of a
 * mask, built from mb's present state: allocations only, the world is
 * not touched. */
struct Reduced {
  std::unique_ptr<btMultiBody> mb;
  std::unique_ptr<btCompoundShape> shape;
  std::unique_ptr<LinkCollider> col;
  std::vector<std::unique_ptr<LinkCollider>> link_cols;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<int> child_link, to_mb, a3;
  btQuaternion q_RP;
  btVector3 r_RP;
};

/* Base: the bus and the frozen ports' links as one rigid body in the
 * principal axes R of their composite inertia, at its COM; links: the
 * other ports', as in mb (setup_port_links from R), at mb's joint
 * positions and rates.  The lock is momentum-preserving: the whole
 * cubesat's linear momentum and angular momentum about its COM, frozen
 * joints' rates included, carry over (through the base twist; with every
 * port frozen, directly: v = p / M, w = I^-1 L). */
static void build_reduced(const phys_world *w, size_t body, unsigned mask, Reduced &r) {
  const Body &b = *w->bodies[body];
  const btMultiBody &mb = *b.mb;
  const int n = mb.getNumLinks();
  std::vector<char> in((size_t)n, 0); /* link i frozen */
  int n_active = 0;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    const bool fr = ((mask >> k) & 1u) != 0;
    for (int i = e.l3; i < e.ext0 + e.n_ext; i++) in[(size_t)i] = fr;
    if (!fr) n_active += 2 + e.n_ext;
  }
  const Momentum m = momentum_of(mb); /* joint rates included */
  const Momentum c = n_active == 0 ? m : momentum_of(mb, &in);
  double I[3][3], V[3][3], lam[3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) I[i][j] = 0.5 * (c.I_c[i][j] + c.I_c[j][i]);
  jacobi3(I, V, lam);
  canonical_axes(V, lam);
  const btMatrix3x3 R_WR(V[0][0], V[0][1], V[0][2], V[1][0], V[1][1], V[1][2], V[2][0], V[2][1],
                         V[2][2]);
  btQuaternion q_WR;
  R_WR.getRotation(q_WR);
  q_WR.normalize();
  const btQuaternion q_RW = q_WR.inverse();
  r.q_RP = q_RW * mb.getWorldToBaseRot().inverse();
  r.r_RP = quatRotate(q_RW, mb.getBasePos() - c.c);
  r.mb = std::make_unique<btMultiBody>(n_active, c.M, btVector3(lam[0], lam[1], lam[2]), false, false);
  btMultiBody &red = *r.mb;
  r.a3.assign(b.ehs.size(), -1);
  int link = 0;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    if ((mask >> k) & 1u) continue;
    btQuaternion q_MP;
    btVector3 C_P;
    port_mount(b, b.specs[k], &q_MP, &C_P);
    setup_port_links(red, link, b.specs[k], q_MP * r.q_RP.inverse(), quatRotate(r.q_RP, C_P) + r.r_RP);
    r.a3[k] = link;
    for (int j = 0; j < 2 + e.n_ext; j++) r.to_mb.push_back(e.l3 + j);
    link += 2 + e.n_ext;
  }
  red.finalizeMultiDof();
  for (int i = 0; i < n_active; i++) {
    red.setJointPos(i, mb.getJointPos(r.to_mb[(size_t)i]));
    red.setJointVel(i, mb.getJointVel(r.to_mb[(size_t)i]));
    red.getLink(i).m_jointDamping = 0;
    red.getLink(i).m_jointFriction = 0;
  }
  red.setBasePos(c.c);
  red.setWorldToBaseRot(q_WR.inverse());
  if (n_active == 0) {
    red.setBaseVel(m.p / m.M);
    red.setBaseOmega(m.I_c.inverse() * m.L);
  } else {
    /* the bus's twist, then the frozen joints' share of the momentum
     * through the base (as conserve() does) */
    const btVector3 om = mb.getBaseOmega();
    const btVector3 v = mb.getBaseVel() + om.cross(c.c - mb.getBasePos());
    red.setBaseOmega(om);
    red.setBaseVel(v);
    const Momentum m1 = momentum_of(red);
    const btVector3 dw = m1.I_c.inverse() * (m.L - m1.L);
    const btVector3 dv = ((m.p - m1.p) - dw.cross(m1.M * (m1.c - c.c))) / m1.M;
    red.setBaseOmega(om + dw);
    red.setBaseVel(v + dv);
    red.setHasSelfCollision(false);
  }
  red.setLinearDamping(0.0);
  red.setAngularDamping(0.0);
  red.setCanSleep(false);
  red.setUseGyroTerm(true);
  red.setMaxCoordinateVelocity(kMaxCoordinateVelocity);
  /* base collider: the bus box, where it is, and every frozen link's
   * shape where it is, compounds flattened (a contact names only the
   * innermost child) */
  const BusState bs = bus_state(b);
  r.shape = std::make_unique<btCompoundShape>(false, 1);
  r.shape->addChildShape(btTransform(q_RW * bs.q_WB, quatRotate(q_RW, bs.r - c.c)), b.box.get());
  r.child_link.assign(1, -1);
  const btTransform T_RW = btTransform(q_WR, c.c).inverse();
  for (const auto &lc : b.link_cols) {
    if (!in[(size_t)lc->m_link]) continue;
    const btTransform T = T_RW * link_world_transform(mb, lc->m_link);
    btCollisionShape *cs = lc->getCollisionShape();
    if (cs->isCompound()) {
      auto *cc = static_cast<btCompoundShape *>(cs);
      for (int ch = 0; ch < cc->getNumChildShapes(); ch++) {
        r.shape->addChildShape(T * cc->getChildTransform(ch), cc->getChildShape(ch));
        r.child_link.push_back(lc->m_link);
      }
    } else {
      r.shape->addChildShape(T, cs);
      r.child_link.push_back(lc->m_link);
    }
  }
  r.col = std::make_unique<LinkCollider>(&red, -1);
  r.col->setCollisionShape(r.shape.get());
  r.col->setWorldTransform(red.getBaseWorldTransform());
  r.col->setActivationState(DISABLE_DEACTIVATION);
  r.col->setUserIndex((int)body);
  red.setBaseCollider(r.col.get());
  /* the other ports' links collide as in mb */
  for (int i = 0; i < n_active; i++) {
    r.link_cols.push_back(std::make_unique<LinkCollider>(&red, i));
    LinkCollider &lc = *r.link_cols.back();
    lc.setCollisionShape(mb.getLink(r.to_mb[(size_t)i]).m_collider->getCollisionShape());
    lc.setWorldTransform(link_world_transform(red, i));
    lc.setActivationState(DISABLE_DEACTIVATION);
    lc.setUserIndex((int)body);
    red.getLink(i).m_collider = &lc;
  }
  for (size_t k = 0; k < b.ehs.size(); k++)
    if (r.a3[k] >= 0) make_port_constraints(&red, r.a3[k], b.ehs[k].n_ext, b.specs[k], r.constraints);
}

/* Put r (null: mb itself) in the world in place of the cubesat's present
 * model, with `mask` its frozen ports; the latches on it follow. */
static void swap_model(phys_world *w, size_t body, Reduced *r, unsigned mask) {
  Body &b = *w->bodies[body];
  w->ver++; /* every cached state goes stale, whatever happens below (an
               allocation failure part-way included) */
  /* the latches' new constraints first: allocating, before the world changes */
  std::vector<size_t> ls;
  std::vector<std::unique_ptr<btMultiBodyFixedConstraint>> nc;
  for (size_t i = 0; i < w->latches.size(); i++) {
    const Latch &l = w->latches[i];
    if (!l.c || (l.a != body && l.b != body)) continue;
    btMultiBody *m[2];
    int tip[2];
    for (int s = 0; s < 2; s++) {
      const size_t bi = s == 0 ? l.a : l.b;
      const size_t k = (size_t)(s == 0 ? l.ka : l.kb);
      Body &x = *w->bodies[bi];
      const EhsLinks &e = x.ehs[k];
      if (bi == body) {
        m[s] = r ? r->mb.get() : x.mb.get();
        tip[s] = tip_of(e, r ? r->a3[k] : e.l3);
      } else {
        m[s] = &x.active();
        tip[s] = tip_of(e, e.a3);
      }
    }
    nc.push_back(latch_constraint(m[0], tip[0], m[1], tip[1], l, w->dt_s));
    ls.push_back(i);
  }
  for (size_t i : ls) {
    Latch &l = w->latches[i];
    w->world.removeMultiBodyConstraint(l.c.get());
    set_touch(w, *tip_collider(*w->bodies[l.a], (size_t)l.ka), *tip_collider(*w->bodies[l.b], (size_t)l.kb),
              true);
  }
  btMultiBody &mb = *b.mb;
  if (b.red) {
    for (auto &c : b.red_constraints) w->world.removeMultiBodyConstraint(c.get());
    for (auto &c : b.red_link_cols) w->world.removeCollisionObject(c.get());
    w->world.removeCollisionObject(b.red_col.get());
    w->world.removeMultiBody(b.red.get());
  } else {
    for (auto &c : b.constraints) w->world.removeMultiBodyConstraint(c.get());
    for (auto &c : b.link_cols) w->world.removeCollisionObject(c.get());
    w->world.removeCollisionObject(b.base_col.get());
    w->world.removeMultiBody(&mb);
  }
  /* the frozen ports' joints stop (their momentum went to red's base) */
  for (size_t k = 0; k < b.ehs.size(); k++)
    if ((mask >> k) & 1u)
      for (int i = b.ehs[k].l3; i < b.ehs[k].ext0 + b.ehs[k].n_ext; i++) mb.setJointVel(i, 0.0);
  if (r) {
    b.red = std::move(r->mb);
    b.red_shape = std::move(r->shape);
    b.red_col = std::move(r->col);
    b.red_link_cols = std::move(r->link_cols);
    b.red_constraints = std::move(r->constraints);
    b.red_child_link = std::move(r->child_link);
    b.red_to_mb = std::move(r->to_mb);
    b.q_RP = r->q_RP;
    b.r_RP = r->r_RP;
    w->world.addMultiBody(b.red.get());
    w->world.addCollisionObject(b.red_col.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &lc : b.red_link_cols)
      w->world.addCollisionObject(lc.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &c : b.red_constraints) w->world.addMultiBodyConstraint(c.get());
    for (size_t k = 0; k < b.ehs.size(); k++) b.ehs[k].a3 = r->a3[k];
  } else {
    w->world.addMultiBody(&mb);
    b.base_col->setWorldTransform(mb.getBaseWorldTransform());
    w->world.addCollisionObject(b.base_col.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    for (auto &lc : b.link_cols) {
      lc->setWorldTransform(link_world_transform(mb, lc->m_link));
      w->world.addCollisionObject(lc.get(), btBroadphaseProxy::DefaultFilter, w->contact_mask);
    }
    for (auto &c : b.constraints) w->world.addMultiBodyConstraint(c.get());
    b.red_constraints.clear();
    b.red_link_cols.clear();
    b.red_col.reset();
    b.red_shape.reset();
    b.red.reset();
    b.red_child_link.clear();
    b.red_to_mb.clear();
    for (EhsLinks &e : b.ehs) e.a3 = e.l3;
  }
  b.frozen_mask = mask;
  if (b.red) sync_reduced(b);
  for (size_t j = 0; j < ls.size(); j++) {
    Latch &l = w->latches[ls[j]];
    l.c = std::move(nc[j]);
    w->world.addMultiBodyConstraint(l.c.get());
    set_touch(w, *tip_collider(*w->bodies[l.a], (size_t)l.ka), *tip_collider(*w->bodies[l.b], (size_t)l.kb),
              false);
  }
  w->ver++;
}

/* Freeze exactly the ports of `mask` (phys_freeze_ports). */
static int set_frozen(phys_world *w, size_t body, unsigned mask) {
  Body &b = *w->bodies[body];
  if (b.ehs.empty()) return PHYS_OK;
  mask &= (1u << b.ehs.size()) - 1u;
  if (mask == b.frozen_mask) return PHYS_OK;
  for (const Latch &l : w->latches)
    if (l.c && ((l.a == body && ((mask >> l.ka) & 1u)) || (l.b == body && ((mask >> l.kb) & 1u))))
      return PHYS_ERR_STATE; /* a latched tip cannot freeze */
  try {
    if (b.red) {
      sync_reduced(b);
      w->ver++;
    }
    std::unique_ptr<Reduced> r;
    if (mask != 0) {
      r = std::make_unique<Reduced>();
      build_reduced(w, body, mask, *r);
    }
    swap_model(w, body, r.get(), mask);
    return PHYS_OK;
  } catch (const std::bad_alloc &) {
    return PHYS_ERR_NOMEM;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

int phys_freeze(phys_world *w, size_t body) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  return set_frozen(w, body, ~0u);
}

int phys_unfreeze(phys_world *w, size_t body) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  return set_frozen(w, body, 0u);
}

int phys_freeze_ports(phys_world *w, size_t body, unsigned mask) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  if (mask >> w->bodies[body]->ehs.size()) return PHYS_ERR_ARG;
  return set_frozen(w, body, mask);
}

int phys_frozen_ports(const phys_world *w, size_t body, unsigned *mask) {
  if (!w || !mask || body >= w->bodies.size()) return PHYS_ERR_ARG;
  *mask = w->bodies[body]->frozen_mask;
  return PHYS_OK;
}

int phys_is_frozen(const phys_world *w, size_t body) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  return w->bodies[body]->all_frozen() ? 1 : 0;
}

/* Which cubesat and which part a collider is: user index = body; a link
 * collider names its link (red's through red_to_mb); a child of red's base
 * compound names it through red_child_link. */
static void part_of(const phys_world *w, const btCollisionObject *o, int child, size_t *body,
                    int *port, int *tip) {
  *body = (size_t)o->getUserIndex();
  *port = -1;
  *tip = 0;
  const Body &b = *w->bodies[*body];
  int link = -1;
  if (const auto *lc = btMultiBodyLinkCollider::upcast(o)) {
    if (lc->m_link >= 0)
      link = b.red && lc->m_multiBody == b.red.get() ? b.red_to_mb[(size_t)lc->m_link] : lc->m_link;
    else if (b.red && child >= 0 && (size_t)child < b.red_child_link.size())
      link = b.red_child_link[(size_t)child];
  }
  if (link < 0) return;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    if (link >= e.l3 && link < e.ext0 + e.n_ext) {
      *port = (int)k;
      *tip = link == e.ext0 + e.n_ext - 1;
    }
  }
}

/* The contacts of the step just taken (Bullet's manifolds: collision
 * detection runs at the start of each step), deepest point per manifold. */
static void collect_contacts(phys_world *w) {
  w->contacts.clear();
  btDispatcher *d = w->world.getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); m++) {
    const btPersistentManifold *mf = d->getManifoldByIndexInternal(m);
    int best = -1;
    for (int j = 0; j < mf->getNumContacts(); j++)
      if (mf->getContactPoint(j).getDistance() <= 0.0 &&
          (best < 0 || mf->getContactPoint(j).getDistance() < mf->getContactPoint(best).getDistance()))
        best = j;
    if (best < 0) continue;
    const btManifoldPoint &pt = mf->getContactPoint(best);
    phys_contact c;
    part_of(w, mf->getBody0(), pt.m_index0, &c.body_a, &c.port_a, &c.tip_a);
    part_of(w, mf->getBody1(), pt.m_index1, &c.body_b, &c.port_b, &c.tip_b);
    if (c.body_a == c.body_b) continue;
    if (c.body_a > c.body_b) { /* canonical order */
      std::swap(c.body_a, c.body_b);
      std::swap(c.port_a, c.port_b);
      std::swap(c.tip_a, c.tip_b);
    }
    from_bt(0.5 * (pt.getPositionWorldOnA() + pt.getPositionWorldOnB()), c.p_W);
    c.depth_m = -pt.getDistance();
    c.impulse_Ns = pt.getAppliedImpulse();
    w->contacts.push_back(c);
  }
  /* manifold order depends on the broadphase's pair cache: sort for a
   * deterministic report */
  std::sort(w->contacts.begin(), w->contacts.end(), [](const phys_contact &x, const phys_contact &y) {
    if (x.body_a != y.body_a) return x.body_a < y.body_a;
    if (x.body_b != y.body_b) return x.body_b < y.body_b;
    if (x.port_a != y.port_a) return x.port_a < y.port_a;
    if (x.port_b != y.port_b) return x.port_b < y.port_b;
    return x.depth_m > y.depth_m;
  });
}

/* Momentum projection over groups: cubesats joined by a latch or touching
 * in this step exchange momentum, so each connected group is restored as a
 * whole (its linear momentum and its angular momentum about the world
 * origin, H_O, to before + the external impulse) by one rigid twist change
 * of all its members: every particle gets dv + dw x (r - c_G), so dp = M dv
 * and dH_O = I_G dw + M c_G x dv, which keeps latches and contacts as they
 * are.  A lone cubesat is the group of one (conserve). */
static void conserve_groups(phys_world *w) {
  const size_t n = w->bodies.size();
  std::vector<size_t> root(n);
  for (size_t k = 0; k < n; k++) root[k] = k;
  const auto find = [&root](size_t k) {
    while (root[k] != k) k = root[k] = root[root[k]];
    return k;
  };
  const auto join = [&](size_t a, size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) root[a > b ? a : b] = a < b ? a : b;
  };
  for (const Latch &l : w->latches)
    if (l.c) join(l.a, l.b);
  for (const phys_contact &c : w->contacts) join(c.body_a, c.body_b);
  std::vector<size_t> size(n, 0);
  for (size_t k = 0; k < n; k++) size[find(k)]++;
  for (size_t k = 0; k < n; k++)
    if (size[find(k)] == 1)
      w->after[k] = conserve(w->bodies[k]->active(), w->after[k], w->loads[k], w->dt_s);
  for (size_t g = 0; g < n; g++) {
    if (find(g) != g || size[g] < 2) continue;
    btVector3 p_t(0, 0, 0), H_t(0, 0, 0), p1(0, 0, 0), H1(0, 0, 0), c(0, 0, 0);
    double M = 0.0;
    std::vector<Momentum> m1;
    std::vector<size_t> mem;
    for (size_t k = 0; k < n; k++) {
      if (find(k) != g) continue;
      const Momentum &m0 = w->after[k];
      p_t += m0.p + w->loads[k].F * w->dt_s;
      H_t += m0.L + m0.c.cross(m0.p) + w->loads[k].M_O * w->dt_s;
      m1.push_back(momentum_of(w->bodies[k]->active()));
      mem.push_back(k);
      const Momentum &m = m1.back();
      p1 += m.p;
      H1 += m.L + m.c.cross(m.p);
      M += m.M;
      c += m.M * m.c;
    }
    c /= M;
    btMatrix3x3 I_G(0, 0, 0, 0, 0, 0, 0, 0, 0);
    for (const Momentum &m : m1) {
      const btVector3 d = m.c - c;
      const double dd = d.dot(d);
      for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) I_G[r][q] += m.I_c[r][q] + m.M * ((r == q ? dd : 0.0) - d[r] * d[q]);
    }
    const btVector3 dv = (p_t - p1) / M;
    const btVector3 dw = I_G.inverse() * ((H_t - H1) - M * c.cross(dv));
    for (size_t k : mem) {
      btMultiBody &mb = w->bodies[k]->active();
      mb.setBaseOmega(mb.getBaseOmega() + dw);
      mb.setBaseVel(mb.getBaseVel() + dv + dw.cross(mb.getBasePos() - c));
      w->after[k] = momentum_of(mb);
    }
  }
}

/* Apply force F [N] and torque tau [N m] (world) at point at (world) on
 * link `link` of the model in the world (-1 the base; the bus COM for the
 * bus wrench), and account them in ld.  With frozen ports, a load on the
 * base (or on a frozen port: link -1) goes to red's base at its COM with
 * the force's moment. */
static void apply_load(Body &b, int link, const btVector3 &at, const btVector3 &F,
                       const btVector3 &tau, Load &ld) {
  ld.F += F;
  ld.M_O += at.cross(F) + tau;
  if (b.red) {
    btMultiBody &r = *b.red;
    if (link < 0) {
      r.addBaseForce(F);
      r.addBaseTorque(tau + (at - r.getBasePos()).cross(F));
    } else {
      r.addLinkForce(link, F);
      r.addLinkTorque(link, tau);
    }
  } else if (link < 0) {
    b.mb->addBaseForce(F);
    b.mb->addBaseTorque(tau);
  } else {
    b.mb->addLinkForce(link, F);
    b.mb->addLinkTorque(link, tau);
  }
}

/* The orbit's field on every body and link of the model in the world at
 * its COM (a is linear in r, so red's base, a rigid composite, gets M a(c)
 * and the gravity-gradient torque of its composite inertia: the same as
 * the sum over its parts). */
static void apply_orbit(const orbit_field &f, Body &b, Load &ld) {
  const auto one = [&](int link, double m, const btMatrix3x3 &R, const btVector3 &I,
                       const btVector3 &r) {
    double r_I[3], a_I[3], R_IB[3][3], I_B[3][3] = {{I.x(), 0, 0}, {0, I.y(), 0}, {0, 0, I.z()}},
                                                   tau_B[3];
    from_bt(r, r_I);
    if (!finite3(r_I)) throw std::runtime_error("orbit field: position not finite");
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) R_IB[i][j] = R[i][j];
    /* orbit_accel_I and orbit_gg_torque_R bit for bit (the field's
     * direction once per step); Bullet's rotations are orthonormal */
    orbit_field_accel(&f, r_I, a_I);
    orbit_field_gg_torque(&f, R_IB, I_B, tau_B);
    apply_load(b, link, r, m * to_bt(a_I), R * to_bt(tau_B), ld);
  };
  const btMultiBody &mb = b.active();
  const int n = mb.getNumLinks();
  btVector3 pos[kStackLinks];
  btMatrix3x3 rot[kStackLinks];
  std::vector<btVector3> pv;
  std::vector<btMatrix3x3> rv;
  btVector3 *po = pos;
  btMatrix3x3 *R = rot;
  if (n + 1 > kStackLinks) {
    pv.resize((size_t)n + 1);
    rv.resize((size_t)n + 1);
    po = pv.data();
    R = rv.data();
  }
  link_frames(mb, R, po);
  for (int i = -1; i < n; i++)
    one(i, i < 0 ? mb.getBaseMass() : mb.getLinkMass(i), R[i + 1],
        i < 0 ? mb.getBaseInertia() : mb.getLinkInertia(i), po[i + 1]);
}

int phys_step(phys_world *w) {
  if (!w) return PHYS_ERR_ARG;
  w->ver++; /* every cached state goes stale, whatever happens below */
  try {
    /* What each cubesat's momentum must be after the step: before (the
     * last projection's target, or measured for a body new since), plus
     * the external impulse of its Load. */
    if (w->conserve)
      for (size_t k = w->after.size(); k < w->bodies.size(); k++)
        w->after.push_back(momentum_of(*w->bodies[k]->mb));
    const double t = (double)w->steps * w->dt_s;
    orbit_field field;
    if (w->orbit.model != ORBIT_NONE && orbit_field_at(&w->orbit, t, &field) != ORBIT_OK)
      throw std::runtime_error("orbit field");
    w->loads.assign(w->bodies.size(), Load{});
    for (size_t k = 0; k < w->bodies.size(); k++) {
      Body &b = *w->bodies[k];
      Load &ld = w->loads[k];
      /* Bullet wants forces and torques in world axes at the COM, and
       * clears them after every stepSimulation call.  The bus wrench acts
       * at the bus COM (mb's base, which sync_reduced keeps in step). */
      const btQuaternion q_WB = (b.q_BP * b.mb->getWorldToBaseRot()).inverse();
      apply_load(b, -1, b.mb->getBasePos(), b.force_W, quatRotate(q_WB, b.torque_B), ld);
      b.force_W.setZero();
      b.torque_B.setZero();
      for (EhsLinks &e : b.ehs) {
        if (!e.tip_set) continue;
        const int tip = e.ext0 + e.n_ext - 1;
        apply_load(b, e.a3 < 0 ? -1 : tip_of(e, e.a3), b.mb->localPosToWorld(tip, btVector3(0, 0, 0)),
                   e.tip_F, e.tip_tau, ld);
        e.tip_F.setZero();
        e.tip_tau.setZero();
        e.tip_set = false;
      }
      if (w->orbit.model != ORBIT_NONE) apply_orbit(field, b, ld);
      btMultiBody &am = b.active();
      for (EhsLinks &e : b.ehs) {
        /* joint efforts are internal: Bullet applies each equal and opposite
         * to the link and its parent; a frozen port's joints are held, its
         * efforts do nothing */
        if (e.a3 >= 0) {
          am.addJointTorque(e.a3, e.tau3);
          am.addJointTorque(e.a3 + 1, e.tau2);
          for (int j = 0; j < e.n_ext; j++) am.addJointTorque(e.a3 + 2 + j, e.w[j] * e.f_x);
        }
        e.tau3 = e.tau2 = e.f_x = 0.0;
      }
    }
    /* maxSubSteps = 0: exactly one internal step of dt (NOTES.md; see
     * btDiscreteDynamicsWorld::stepSimulation, "variable timestep" branch). */
    const int n = w->world.stepSimulation(w->dt_s, 0, w->dt_s);
    if (n != 1) return PHYS_ERR_BULLET;
    w->steps++;
    collect_contacts(w);
    if (w->conserve) conserve_groups(w);
    for (auto &bp : w->bodies)
      if (bp->red) sync_reduced(*bp);
    for (Latch &l : w->latches) {
      if (!l.c) continue;
      btVector3 f(0, 0, 0), m(0, 0, 0);
      for (int i = 0; i < 3; i++) f[i] = l.c->getAppliedImpulse(i);
      for (int i = 0; i < 3; i++) m[i] = l.c->getAppliedImpulse(3 + i);
      l.load_N = f.length() / w->dt_s;
      l.moment_Nm = m.length() / w->dt_s;
    }
    w->ver++;
    return PHYS_OK;
  } catch (const std::bad_alloc &) {
    return PHYS_ERR_NOMEM;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

/* Bullet's step is leapfrog for a position-only field: v(k+1) = v(k) +
 * a(r(k)) dt, r(k+1) = r(k) + v(k+1) dt, with the stored velocity a
 * half-step one.  Starting it from the synchronous velocity leaves a
 * constant a dt/2 offset that drifts along-track (1.1 mm per orbit at 10 m
 * and 200 Hz, tests/physics orbit_cw_free_drift); the standard start is a
 * half kick back, v(-1/2) = v(0) - a(r(0)) dt/2 (about 3e-8 m/s here). */
static void orbit_half_kick(phys_world *w, Body &b) {
  const double t = (double)w->steps * w->dt_s;
  btMultiBody &mb = b.active();
  const Momentum m = momentum_of(*b.mb);
  double c[3], a[3];
  from_bt(m.c, c);
  if (orbit_accel_I(&w->orbit, t, c, a) != ORBIT_OK) throw std::runtime_error("orbit field");
  mb.setBaseVel(mb.getBaseVel() - 0.5 * w->dt_s * to_bt(a));
  if (b.red) sync_reduced(b);
}

int phys_set_orbit(phys_world *w, const orbit_params *p) {
  if (!w || !p) return PHYS_ERR_ARG;
  if (p->model != ORBIT_NONE && (!std::isfinite(p->n_radps) || p->n_radps <= 0.0)) return PHYS_ERR_ARG;
  if (w->steps != 0 || w->orbit.model != ORBIT_NONE) return PHYS_ERR_ARG; /* once, before stepping */
  try {
    w->orbit = *p;
    w->ver++;
    if (p->model != ORBIT_NONE)
      for (auto &bp : w->bodies) orbit_half_kick(w, *bp);
    w->ver++;
    w->after.clear(); /* measured afresh */
    return PHYS_OK;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

double phys_time_s(const phys_world *w) { return w ? (double)w->steps * w->dt_s : 0.0; }

int phys_add_tip_wrench(phys_world *w, size_t body, int k, const double F_W[3],
                        const double tau_W[3]) {
  if (!w || body >= w->bodies.size() || !F_W || !tau_W) return PHYS_ERR_ARG;
  Body &b = *w->bodies[body];
  if (k < 0 || (size_t)k >= b.ehs.size()) return PHYS_ERR_ARG;
  if (!finite3(F_W) || !finite3(tau_W)) return PHYS_ERR_ARG;
  EhsLinks &e = b.ehs[(size_t)k];
  e.tip_F += to_bt(F_W);
  e.tip_tau += to_bt(tau_W);
  e.tip_set = true;
  return PHYS_OK;
}

int phys_set_contacts(phys_world *w, int on) {
  if (!w || !w->bodies.empty()) return PHYS_ERR_STATE;
  w->contact_mask = on ? (int)btBroadphaseProxy::AllFilter : 0;
  return PHYS_OK;
}

/* Let two colliders touch or not; dropping their pairs (and so their
 * contact manifolds) either way. */
static void set_touch(phys_world *w, LinkCollider &a, LinkCollider &b, bool touch) {
  for (LinkCollider *c : {&a, &b}) {
    LinkCollider *o = c == &a ? &b : &a;
    auto &v = c->ignore;
    v.erase(std::remove(v.begin(), v.end(), o), v.end());
    if (!touch) v.push_back(o);
    if (c->getBroadphaseHandle())
      w->world.getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(
          c->getBroadphaseHandle(), w->world.getDispatcher());
  }
}

int phys_latch(phys_world *w, size_t a, int ka, size_t b, int kb, double F_hold_N) {
  if (!w || a >= w->bodies.size() || b >= w->bodies.size() || a == b) return PHYS_ERR_ARG;
  Body &A = *w->bodies[a], &B = *w->bodies[b];
  if (ka < 0 || (size_t)ka >= A.ehs.size() || kb < 0 || (size_t)kb >= B.ehs.size()) return PHYS_ERR_ARG;
  if (!std::isfinite(F_hold_N) || F_hold_N <= 0.0) return PHYS_ERR_ARG;
  if (A.ehs[(size_t)ka].a3 < 0 || B.ehs[(size_t)kb].a3 < 0) return PHYS_ERR_STATE; /* port frozen */
  for (const Latch &l : w->latches)
    if (l.c && ((l.a == a && l.ka == ka) || (l.b == a && l.kb == ka) || (l.a == b && l.ka == kb) ||
                (l.b == b && l.kb == kb)))
      return PHYS_ERR_STATE; /* a port holds one latch */
  try {
    /* the tips' links in the models in the world (mb, or red while other
     * ports are frozen) */
    const EhsLinks &ea = A.ehs[(size_t)ka], &eb = B.ehs[(size_t)kb];
    const int la = tip_of(ea, ea.a3), lb = tip_of(eb, eb.a3);
    /* at the present relative pose (no snap): pivot at A's contact point,
     * frames aligned as they are */
    const btTransform TA = link_world_transform(A.active(), la), TB = link_world_transform(B.active(), lb);
    Latch l;
    l.a = a;
    l.b = b;
    l.ka = ka;
    l.kb = kb;
    l.F_hold = F_hold_N;
    l.pivot_b = TB.inverse() * TA.getOrigin();
    l.frame_b = TB.getBasis().transpose() * TA.getBasis();
    l.c = latch_constraint(&A.active(), la, &B.active(), lb, l, w->dt_s);
    w->latches.push_back(std::move(l));
    w->world.addMultiBodyConstraint(w->latches.back().c.get());
    /* the two end effectors no longer collide with each other (and their
     * contact manifolds go: the pairs come back at the next broadphase) */
    set_touch(w, *tip_collider(A, (size_t)ka), *tip_collider(B, (size_t)kb), false);
    return (int)(w->latches.size() - 1);
  } catch (const std::bad_alloc &) {
    return PHYS_ERR_NOMEM;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

int phys_unlatch(phys_world *w, int id) {
  if (!w || id < 0 || (size_t)id >= w->latches.size() || !w->latches[(size_t)id].c) return PHYS_ERR_ARG;
  Latch &l = w->latches[(size_t)id];
  w->world.removeMultiBodyConstraint(l.c.get());
  l.c.reset();
  set_touch(w, *tip_collider(*w->bodies[l.a], (size_t)l.ka), *tip_collider(*w->bodies[l.b], (size_t)l.kb),
            true);
  return PHYS_OK;
}

int phys_latch_load(const phys_world *w, int id, double *force_N, double *moment_Nm) {
  if (!w || id < 0 || (size_t)id >= w->latches.size() || !w->latches[(size_t)id].c) return PHYS_ERR_ARG;
  const Latch &l = w->latches[(size_t)id];
  if (force_N) *force_N = l.load_N;
  if (moment_Nm) *moment_Nm = l.moment_Nm;
  return PHYS_OK;
}

int phys_contacts(const phys_world *w, const phys_contact **out, size_t *n) {
  if (!w || !out || !n) return PHYS_ERR_ARG;
  *out = w->contacts.data();
  *n = w->contacts.size();
  return PHYS_OK;
}

int phys_get_state(const phys_world *w, size_t body, phys_body_state *out) {
  if (!w || !out || body >= w->bodies.size()) return PHYS_ERR_ARG;
  try {
    const Body &b = *w->bodies[body];
    if (b.bus_ver != w->ver) {
      b.bus_cache = bus_state(b);
      b.bus_ver = w->ver;
    }
    const BusState &s = b.bus_cache;
    from_bt(s.r, out->r);
    quat_from_bt(s.q_WB, out->q);
    from_bt(s.v, out->v);
    from_bt(s.w_B, out->w_B);
    from_bt(s.r_com, out->r_com);
    from_bt(s.v_com, out->v_com);
    return PHYS_OK;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

int phys_get_mass(const phys_world *w, size_t body, double *mass_kg, double I_B[3][3]) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  const Body &b = *w->bodies[body];
  if (mass_kg) *mass_kg = b.mass_kg;
  if (I_B) std::memcpy(I_B, b.I_B, sizeof b.I_B);
  return PHYS_OK;
}


int phys_set_ehs_effort(phys_world *w, size_t body, int k, double tau3, double tau2, double f_x) {
  if (!w || body >= w->bodies.size()) return PHYS_ERR_ARG;
  Body &b = *w->bodies[body];
  if (k < 0 || (size_t)k >= b.ehs.size()) return PHYS_ERR_ARG;
  if (!std::isfinite(tau3) || !std::isfinite(tau2) || !std::isfinite(f_x)) return PHYS_ERR_ARG;
  EhsLinks &e = b.ehs[(size_t)k];
  e.tau3 = tau3;
  e.tau2 = tau2;
  e.f_x = f_x;
  return PHYS_OK;
}

/* Every port's phys_ehs_state of b into b.ehs_cache, without (ehs_pose)
 * and with (ehs_vel, the links' velocities once for all ports) the tips'
 * velocities: the drives, the magnets and the telemetry need only the
 * first, the capture checks the second. */
static void ehs_pose(const Body &b) {
  const btMultiBody &mb = *b.mb;
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    phys_ehs_state *out = &b.ehs_cache[k];
    out->q3 = mb.getJointPos(e.l3);
    out->q2 = mb.getJointPos(e.l2);
    out->q3d = mb.getJointVel(e.l3);
    out->q2d = mb.getJointVel(e.l2);
    /* e is the tip's displacement: the sum along its joint chain */
    double ext = 0.0, extd = 0.0;
    for (int j = 0; j < e.n_ext; j++) {
      ext += mb.getJointPos(e.ext0 + j);
      extd += mb.getJointVel(e.ext0 + j);
    }
    out->x = e.x_folded + ext;
    out->xd = extd;
    /* contact point C + (x - x_folded/2) d = the tip link's COM; d is x of
     * the tip's link frame */
    const int tip = e.ext0 + e.n_ext - 1;
    from_bt(mb.localPosToWorld(tip, btVector3(0, 0, 0)), out->tip_W);
    from_bt(mb.localDirToWorld(tip, btVector3(1, 0, 0)), out->tip_axis_W);
  }
}

static void ehs_vel(const Body &b) {
  const btMultiBody &mb = *b.mb;
  const int n = mb.getNumLinks();
  btVector3 om[kStackLinks], ve[kStackLinks];
  std::vector<btVector3> ov, vv;
  btVector3 *o = om, *v = ve;
  if (n + 1 > kStackLinks) {
    ov.resize((size_t)n + 1);
    vv.resize((size_t)n + 1);
    o = ov.data();
    v = vv.data();
  }
  mb.compTreeLinkVelocities(o, v);
  for (size_t k = 0; k < b.ehs.size(); k++) {
    const EhsLinks &e = b.ehs[k];
    const int tip = e.ext0 + e.n_ext - 1;
    from_bt(mb.localDirToWorld(tip, v[tip + 1]), b.ehs_cache[k].tip_v_W);
  }
}

/* The cached state of port k, with the tip's velocity or (with_v 0) with
 * tip_v_W zero. */
static int ehs_get(const phys_world *w, size_t body, int k, phys_ehs_state *out, bool with_v) {
  if (!w || !out || body >= w->bodies.size()) return PHYS_ERR_ARG;
  const Body &b = *w->bodies[body];
  if (k < 0 || (size_t)k >= b.ehs.size()) return PHYS_ERR_ARG;
  try {
    if (b.ehs_ver != w->ver) {
      ehs_pose(b);
      b.ehs_ver = w->ver;
    }
    if (with_v && b.ehs_v_ver != w->ver) {
      ehs_vel(b);
      b.ehs_v_ver = w->ver;
    }
    *out = b.ehs_cache[(size_t)k];
    if (!with_v) out->tip_v_W[0] = out->tip_v_W[1] = out->tip_v_W[2] = 0.0;
    return PHYS_OK;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

int phys_get_ehs_state(const phys_world *w, size_t body, int k, phys_ehs_state *out) {
  return ehs_get(w, body, k, out, true);
}

int phys_get_ehs_pose(const phys_world *w, size_t body, int k, phys_ehs_state *out) {
  return ehs_get(w, body, k, out, false);
}

int phys_get_com(const phys_world *w, size_t body, double c_W[3]) {
  if (!w || !c_W || body >= w->bodies.size()) return PHYS_ERR_ARG;
  try {
    from_bt(momentum_of(*w->bodies[body]->mb).c, c_W);
    return PHYS_OK;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

int phys_get_momentum(const phys_world *w, size_t body, double p_W[3], double L_W[3]) {
  if (!w || !p_W || !L_W || body >= w->bodies.size()) return PHYS_ERR_ARG;
  try {
    const Momentum m = momentum_of(*w->bodies[body]->mb);
    from_bt(m.p, p_W);
    from_bt(m.L, L_W);
    return PHYS_OK;
  } catch (const std::bad_alloc &) {
    return PHYS_ERR_NOMEM;
  } catch (...) {
    return PHYS_ERR_BULLET;
  }
}

uint64_t phys_digest(const phys_world *w, uint64_t h) {
  if (!w) return h;
  const auto mix = [&h](double x) {
    unsigned char bytes[sizeof x];
    std::memcpy(bytes, &x, sizeof x);
    for (unsigned char c : bytes) {
      h ^= c;
      h *= 0x100000001b3ULL; /* FNV-1a 64 prime */
    }
  };
  try {
    for (const auto &bp : w->bodies) {
      const BusState s = bus_state(*bp);
      double q[4];
      quat_from_bt(s.q_WB, q);
      for (int i = 0; i < 3; i++) mix(s.r[i]);
      for (int i = 0; i < 4; i++) mix(q[i]);
      for (int i = 0; i < 3; i++) mix(s.v[i]);
      for (int i = 0; i < 3; i++) mix(s.w_B[i]);
      const btMultiBody &mb = *bp->mb;
      for (int i = 0; i < mb.getNumLinks(); i++) {
        mix(mb.getJointPos(i));
        mix(mb.getJointVel(i));
      }
    }
  } catch (...) {
    /* bus_state allocates nothing; keep the boundary exception-free anyway */
  }
  return h;
}

const char *phys_strerror(int r) {
  switch (r) {
  case PHYS_OK: return "ok";
  case PHYS_ERR_ARG: return "bad argument";
  case PHYS_ERR_NOMEM: return "out of memory";
  case PHYS_ERR_BULLET: return "exception inside Bullet";
  case PHYS_ERR_STATE: return "not in that state (frozen, latched, or the port is latched)";
  default: return "unknown phys error";
  }
}

} /* extern "C" */
