/* phys_build.cpp — a cubesat as a btMultiBody (phys_impl.h): the base in
 * the principal axes of its inertia, the EHS links, their colliders, gears
 * and end stops.
 *
 * Frames.  B: bus frame, origin at the bus geometric centre.  P: principal
 * frame of the rigid base, origin at the COM, axes the eigenvectors of I_B
 * (btMultiBody stores only a diagonal base inertia).  Every body keeps q_BP
 * (P -> B) and com_B; the conversion (docs/physics.md, "The boom in the
 * world"):
 *   q_WP  = q_WB (x) q_BP                  (Bullet stores q_PW = q_WP^-1)
 *   r_com = r + R_WB com_B
 *   v_com = v + w_W x (R_WB com_B)          (rigid body, w_W = R_WB w_B)
 * and back, with v = v_com + w_W x (r - r_com).
 *
 * Determinism: the principal axes come from a fixed Jacobi iteration, so
 * identical specs give identical bases bit for bit.
 */
#include "phys_impl.h"

#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

#include <cmath>
#include <cstring>

namespace phys {

namespace {

/* Constraint impulse clamp [N s per step]: far above anything an EHS drive
 * (20 N bar, 0.2 N m joints) or an end stop hit at deployment speeds needs,
 * so the gears and limits are never the weak part. */
constexpr double kMaxConstraintImpulse = 1e3;
/* Position correction of the gear constraints (fraction of the ratio error
 * removed per step, Bullet's m_erp).  The velocity rows are exact to the
 * solver's convergence; this only removes the drift that leaves. */
constexpr double kGearErp = 0.2;

/* Folded box edges in mount axes (x_M out of the face, y_M, z_M):
 * docs/physics.md, "The vehicle" (0.200 x 0.12251 x 0.44454 m).  phys_ehs_spec carries no box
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

} // namespace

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

namespace {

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
  /* Bullet's per-link damping/friction fields are unused (docs/physics.md,
   * "Bullet pitfalls the code relies on"): keep them zero; friction is
   * applied by ehs_act. */
  for (int i = 0; i < mb.getNumLinks(); i++) {
    mb.getLink(i).m_jointDamping = 0;
    mb.getLink(i).m_jointFriction = 0;
  }
}

} // namespace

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

namespace {

/* One collider per link, mask 0 (never in contact until contacts arrive). */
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

} // namespace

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

namespace {

void make_ehs_constraints(Body &b, const phys_body_spec &spec) {
  for (size_t k = 0; k < b.ehs.size(); k++)
    make_port_constraints(b.mb.get(), b.ehs[k].l3, b.ehs[k].n_ext, spec.ehs[k], b.constraints);
}

} // namespace

int add_body(phys_world *w, const phys_body_spec *spec) {
  /* --- validate ---------------------------------------------------------- */
  if (!std::isfinite(spec->mass_kg) || spec->mass_kg <= 0.0) return PHYS_EINVAL;
  if (!finite3(spec->com_B) || !finite3(spec->half_extents_B) || !finite3(spec->r) ||
      !finite3(spec->v) || !finite3(spec->w_B))
    return PHYS_EINVAL;
  for (int i = 0; i < 3; i++) {
    if (!(spec->half_extents_B[i] > 0.0)) return PHYS_EINVAL;
    if (!finite3(spec->I_B[i])) return PHYS_EINVAL;
  }
  double tr = spec->I_B[0][0] + spec->I_B[1][1] + spec->I_B[2][2];
  if (!(tr > 0.0)) return PHYS_EINVAL;
  for (int i = 0; i < 3; i++)
    for (int j = i + 1; j < 3; j++)
      if (std::fabs(spec->I_B[i][j] - spec->I_B[j][i]) > 1e-12 * tr) return PHYS_EINVAL;
  if (spec->n_ehs < 0 || spec->n_ehs > PHYS_MAX_EHS) return PHYS_EINVAL;
  for (int k = 0; k < spec->n_ehs; k++)
    if (!valid_ehs(spec->ehs[k])) return PHYS_EINVAL;
  const double qn = std::sqrt(spec->q[0] * spec->q[0] + spec->q[1] * spec->q[1] +
                              spec->q[2] * spec->q[2] + spec->q[3] * spec->q[3]);
  if (!std::isfinite(qn) || std::fabs(qn - 1.0) > 1e-6) return PHYS_EINVAL;

  /* Symmetrise exactly (upper triangle wins) and diagonalise. */
  double I[3][3], V[3][3], lam[3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) I[i][j] = (j >= i) ? spec->I_B[i][j] : spec->I_B[j][i];
  jacobi3(I, V, lam);
  canonical_axes(V, lam);
  for (int i = 0; i < 3; i++)
    if (!(lam[i] > 0.0)) return PHYS_EINVAL; /* not positive definite */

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

  /* Collider: required or joint motors are ignored (docs/physics.md,
   * "Bullet pitfalls the code relies on").  The bus box is axis-aligned in
   * B and centred on the bus origin, i.e. at -R_PB com_B in P.  Mask 0: it
   * never collides until contacts arrive. */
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

  /* Link colliders (required: without them some multibody constraints are
   * silently dropped), mask 0 like the base; placed at the links' initial
   * poses. */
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
}

} // namespace phys
