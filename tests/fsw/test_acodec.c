/* test_acodec.c — the agent's codec (agents/acodec.h): every wire code of
 * idl/swarm.idl it reads or writes maps to the module value of the same
 * meaning and back (checked by name against the IDL's constants), and the
 * Plan's errors.  No DDS traffic: only the IDL's types. */
#include <stdlib.h>
#include <string.h>

#include "acodec.h"
#include "sd_test.h"

static void acodec_modes(void) {
  static const struct {
    int32_t wire;
    fsw_mode m;
  } map[] = {{swarm_MODE_IDLE, FSW_MODE_IDLE},         {swarm_MODE_GOTO, FSW_MODE_GOTO},
             {swarm_MODE_FREE_DRIFT, FSW_MODE_FREE_DRIFT}, {swarm_MODE_CAPTURE, FSW_MODE_CAPTURE},
             {swarm_MODE_HOLD, FSW_MODE_HOLD},         {swarm_MODE_RELEASE, FSW_MODE_RELEASE},
             {swarm_MODE_TRANSIT, FSW_MODE_TRANSIT},   {swarm_MODE_APPROACH, FSW_MODE_APPROACH},
             {swarm_MODE_STATION, FSW_MODE_STATION},   {swarm_MODE_EXTEND, FSW_MODE_EXTEND},
             {swarm_MODE_FAILED, FSW_MODE_FAILED},     {swarm_MODE_KEEP, FSW_MODE_KEEP}};
  for (size_t i = 0; i < sizeof map / sizeof map[0]; i++) {
    SD_CHECK(acodec_mode(map[i].m) == map[i].wire);
    SD_CHECK(acodec_mode_decode(map[i].wire) == map[i].m);
  }
  SD_CHECK(acodec_mode_decode(swarm_MODE_NONE) == FSW_MODE_UNKNOWN);
  SD_CHECK(acodec_mode_decode(999) == FSW_MODE_UNKNOWN);
  SD_CHECK(acodec_mode(FSW_MODE_UNKNOWN) == swarm_MODE_NONE);
  SD_CHECK(acodec_nav_tier(NAV_TRUTH, NAV_TIER_CAPTURE) == swarm_NAV_TRUTH);
  SD_CHECK(acodec_nav_tier(NAV_ESTIMATED, NAV_TIER_GNSS) == swarm_NAV_GNSS);
  SD_CHECK(acodec_nav_tier(NAV_ESTIMATED, NAV_TIER_VISION) == swarm_NAV_VISION);
  SD_CHECK(acodec_nav_tier(NAV_ESTIMATED, NAV_TIER_CAPTURE) == swarm_NAV_CAPTURE);
  SD_CHECK(strcmp(acodec_event_kind(FSW_EV_TASK_STARTED), "task_started") == 0);
  SD_CHECK(strcmp(acodec_event_kind(FSW_EV_TASK_DONE), "task_done") == 0);
  SD_CHECK(strcmp(acodec_event_kind(FSW_EV_TASK_FAILED), "task_failed") == 0);
  SD_CHECK(strcmp(acodec_event_kind(FSW_EV_MODE_CHANGE), "mode_change") == 0);
  SD_CHECK(strcmp(acodec_event_kind(FSW_EV_PLAN), "plan") == 0);
}

static swarm_Plan plan_of(swarm_Task *t, uint32_t n) {
  swarm_Plan p;
  memset(&p, 0, sizeof p);
  p.agent = 1;
  p.version = swarm_SCHEMA_VERSION;
  p.tasks._buffer = t;
  p.tasks._length = p.tasks._maximum = n;
  return p;
}

static void acodec_plan_tasks(void) {
  swarm_Task w[5];
  memset(w, 0, sizeof w);
  w[0].kind = swarm_TASK_GOTO;
  w[0].profile = swarm_PROFILE_TRIANGULAR;
  w[0].duration_ns = 7;
  w[1].kind = swarm_TASK_EHS;
  w[1].joints = swarm_JOINT_J3 | swarm_JOINT_EXTEND;
  w[1].controller = swarm_CTRL_PID;
  w[1].profile = swarm_PROFILE_TRAPEZOIDAL;
  w[2].kind = swarm_TASK_EHS;
  w[2].joints = swarm_JOINT_J2;
  w[2].controller = swarm_CTRL_MPC;
  w[3].kind = swarm_TASK_CAPTURE;
  w[3].controller = swarm_CTRL_GAIN_SCHEDULED;
  w[3].partner = 5;
  w[3].partner_port = 2;
  w[3].current_A = 0.4;
  w[4].kind = swarm_TASK_RELEASE;
  w[4].timeout_ns = 9;
  const swarm_Plan p = plan_of(w, 5);
  acodec_plan cp;
  char why[128];
  SD_CHECK(acodec_plan_decode(&p, 1, &cp, why, sizeof why) == ACODEC_OK);
  SD_CHECK(cp.n_tasks == 5 && !cp.has_role);
  SD_CHECK(cp.tasks[0].kind == TSK_GOTO && cp.tasks[0].profile == TRAJ_TRIANGULAR && cp.tasks[0].T_ns == 7);
  SD_CHECK(cp.tasks[1].kind == TSK_EHS && cp.tasks[1].joints == (TSK_J3 | TSK_X) && cp.tasks[1].ctrl == EHS_CTRL_PID &&
           cp.tasks[1].profile == TRAJ_TRAPEZOIDAL);
  SD_CHECK(cp.tasks[2].joints == TSK_J2 && cp.tasks[2].ctrl == EHS_CTRL_MPC);
  SD_CHECK(cp.tasks[3].kind == TSK_CAPTURE && cp.tasks[3].ctrl == EHS_CTRL_GAIN_SCHEDULED &&
           cp.tasks[3].partner == 5 && cp.tasks[3].partner_port == 2 && cp.tasks[3].current_A == 0.4);
  SD_CHECK(cp.tasks[4].kind == TSK_RELEASE && cp.tasks[4].timeout_ns == 9);
  const fsw_plan v = acodec_plan_view(&cp);
  SD_CHECK(v.tasks == cp.tasks && v.n_tasks == 5 && v.role == NULL);
  acodec_plan_free(&cp);
  /* a re-plan's revision, effect tick, edges, members and their slots */
  {
    swarm_Plan q = p;
    int32_t ids[2] = {4, 7};
    double sl[6] = {1, 2, 3, 4, 5, 6};
    q.revision = 2;
    q.effect_tick = 401;
    q.structure_edges = 4;
    q.members._buffer = ids;
    q.members._length = q.members._maximum = 2;
    q.member_slot_L._buffer = sl;
    q.member_slot_L._length = q.member_slot_L._maximum = 6;
    SD_CHECK(acodec_plan_decode(&q, 1, &cp, why, sizeof why) == ACODEC_OK);
    const fsw_plan r = acodec_plan_view(&cp);
    SD_CHECK(r.revision == 2 && r.effect_tick == 401 && r.structure_edges == 4 && r.n_members == 2);
    SD_CHECK(r.members[1] == 7 && r.member_slot_L != NULL && r.member_slot_L[1][0] == 4 && r.member_slot_L[1][2] == 6);
    acodec_plan_free(&cp);
    q.member_slot_L._length = 5; /* not 3 per member: none */
    SD_CHECK(acodec_plan_decode(&q, 1, &cp, why, sizeof why) == ACODEC_OK && cp.member_slot_L == NULL);
    acodec_plan_free(&cp);
  }
  /* an unknown kind names the task */
  w[2].kind = 77;
  SD_CHECK(acodec_plan_decode(&p, 1, &cp, why, sizeof why) == ACODEC_EKIND);
  SD_CHECK(strstr(why, "task 2") != NULL && strstr(why, "77") != NULL);
  SD_CHECK(acodec_plan_decode(NULL, 1, &cp, why, sizeof why) == ACODEC_EINVAL);
}

static void acodec_plan_role(void) {
  swarm_Task w[6];
  memset(w, 0, sizeof w);
  w[0].kind = swarm_TASK_SLOT;
  w[0].flags = swarm_SLOT_KEEP;
  w[0].duration_ns = 2000000000;
  w[0].tolerance_m = 3.0;
  w[0].undock_ns = 42;
  w[0].approach_dir[0] = 1.0;
  const int32_t edge[3] = {swarm_EDGE_TO_PARENT, swarm_EDGE_TO_CHILD, swarm_EDGE_CYCLE};
  for (int i = 0; i < 3; i++) {
    w[1 + i].kind = swarm_TASK_DOCK;
    w[1 + i].port = i;
    w[1 + i].edge_type = edge[i];
    w[1 + i].timeout_ns = 500000000;
  }
  swarm_Plan p = plan_of(w, 4);
  acodec_plan cp;
  char why[160];
  SD_CHECK(acodec_plan_decode(&p, 3, &cp, why, sizeof why) == ACODEC_OK);
  SD_CHECK(cp.has_role && cp.n_tasks == 0 && cp.role.id == 3);
  SD_CHECK(cp.role.keep == 1 && cp.role.root == 0 && cp.role.undock_ns == 42);
  SD_CHECK(cp.role.transit_s == 2.0 && cp.role.approach_m == 3.0 && cp.role.n_docks == 3);
  SD_CHECK(cp.role.docks[0].type == GD_EDGE_TREE_CHILD && cp.role.docks[1].type == GD_EDGE_TREE_PARENT &&
           cp.role.docks[2].type == GD_EDGE_CLOSING);
  SD_CHECK(cp.role.docks[0].capture_timeout_s == 0.5);
  const fsw_plan v = acodec_plan_view(&cp);
  SD_CHECK(v.role == &cp.role);
  acodec_plan_free(&cp);
  w[0].flags = swarm_SLOT_ROOT;
  SD_CHECK(acodec_plan_decode(&p, 3, &cp, why, sizeof why) == ACODEC_OK && cp.role.root == 1 && cp.role.keep == 0);
  acodec_plan_free(&cp);
  /* a role with another task, two slots, too many docks */
  w[4].kind = swarm_TASK_GOTO;
  p = plan_of(w, 5);
  SD_CHECK(acodec_plan_decode(&p, 3, &cp, why, sizeof why) == ACODEC_EROLE && strstr(why, "1 slots, 1 others"));
  w[4].kind = swarm_TASK_SLOT;
  SD_CHECK(acodec_plan_decode(&p, 3, &cp, why, sizeof why) == ACODEC_EROLE && strstr(why, "2 slots"));
  w[4].kind = swarm_TASK_DOCK;
  w[5].kind = swarm_TASK_DOCK;
  p = plan_of(w, 6);
  SD_CHECK(acodec_plan_decode(&p, 3, &cp, why, sizeof why) == ACODEC_EDOCKS);
}

static void acodec_samples(void) {
  /* Sensors: the vision codes in nav.h's terms (0 bus / 1 tip; camera 0 +x,
   * 1 -x; anything else -1), at most NAV_MAX_VISION targets */
  swarm_Sensors s;
  memset(&s, 0, sizeof s);
  swarm_VisionTarget t[NAV_MAX_VISION + 2];
  memset(t, 0, sizeof t);
  t[0].kind = swarm_TARGET_TIP;
  t[0].cam = swarm_CAM_MINUS_X;
  t[1].kind = swarm_TARGET_BUS;
  t[1].cam = swarm_CAM_PLUS_X;
  t[2].kind = 9;
  t[2].cam = 9;
  s.vision._buffer = t;
  s.vision._length = NAV_MAX_VISION + 2;
  s.tick = 12;
  s.latched[1] = 7;
  s.wheel_h_B[2] = -0.125;
  s.run_state = swarm_RUN_RUNNING;
  fsw_in in;
  acodec_sensors_decode(&s, &in);
  SD_CHECK(in.tick == 12 && in.n_vision == NAV_MAX_VISION && in.latched[1] == 1 && in.latched[0] == 0);
  SD_CHECK(in.wheel_h_B[2] == -0.125 && in.wheel_h_B[0] == 0.0);
  SD_CHECK(in.vision[0].kind == NAV_TARGET_TIP && in.vision[0].cam == 1);
  SD_CHECK(in.vision[1].kind == NAV_TARGET_BUS && in.vision[1].cam == 0);
  SD_CHECK(in.vision[2].kind == -1 && in.vision[2].cam == -1);
  SD_CHECK(!acodec_run_ended(&s));
  s.run_state = swarm_RUN_ENDED;
  SD_CHECK(acodec_run_ended(&s));
  /* a status written and read back as a partner's */
  fsw_status st;
  memset(&st, 0, sizeof st);
  st.mode = FSW_MODE_EXTEND;
  st.task_index = 4;
  st.nav = NAV_ESTIMATED;
  st.nav_tier = NAV_TIER_VISION;
  st.P_diag[0] = 0.25;
  st.r_est_LVLH[2] = -3.0;
  st.latched_mask = 5;
  st.joined = 1;
  st.wheel_h_B[1] = 0.375;
  st.actuator_fault_mask = FSW_ACT_OUT | (1 << (3 * AFD_THRUSTER + 1)); /* thruster y, out */
  swarm_AgentStatus w;
  acodec_status_encode(2, 30, 3000000000, &st, &w);
  SD_CHECK(w.agent == 2 && w.tick == 30 && w.mode == swarm_MODE_EXTEND && w.nav_tier == swarm_NAV_VISION &&
           w.task_index == 4 && w.joined && w.latched_mask == 5);
  fsw_peer_status b;
  acodec_status_decode(&w, &b);
  SD_CHECK(b.agent == 2 && b.tick == 30 && b.t_ns == 3000000000 && b.mode == FSW_MODE_EXTEND && !b.nav_truth);
  SD_CHECK(b.P_diag[0] == 0.25 && b.r_LVLH[2] == -3.0 && b.latched_mask == 5 && b.joined == 1);
  SD_CHECK(w.wheel_h_B[1] == 0.375 && b.wheel_h_B[1] == 0.375 && b.wheel_h_B[0] == 0.0);
  SD_CHECK(w.actuator_fault_mask == (swarm_ACT_FAULT_OUT | swarm_ACT_FAULT_THRUSTER_Y) &&
           b.actuator_fault_mask == w.actuator_fault_mask);
  st.nav = NAV_TRUTH;
  acodec_status_encode(2, 30, 3000000000, &st, &w);
  acodec_status_decode(&w, &b);
  SD_CHECK(w.nav_tier == swarm_NAV_TRUTH && b.nav_truth);
  /* the command; the hello of tick -1 */
  fsw_command c;
  memset(&c, 0, sizeof c);
  c.force_B[1] = 0.05;
  c.ehs_braked[3] = 1;
  c.tasks_done = 2;
  swarm_Command m;
  acodec_command_encode(2, 30, 3000000000, &c, &m);
  SD_CHECK(m.agent == 2 && m.tick == 30 && m.force_B[1] == 0.05 && m.ehs_braked[3] == 1 && m.ehs_braked[0] == 0 &&
           m.tasks_done == 2);
  acodec_hello(4, &m, &w);
  SD_CHECK(m.agent == 4 && m.tick == -1 && w.tick == -1 && w.task_index == -1 && w.q_est_LVLH_B[0] == 1.0 &&
           w.mode == swarm_MODE_IDLE && w.nav_tier == swarm_NAV_TRUTH);
}

/* Sensors.run_state and dropped: RUN_OUT neither ends the run nor is a
 * sample to answer; the dropped flag reaches the flight software. */
static void acodec_run_states(void) {
  swarm_Sensors s;
  memset(&s, 0, sizeof s);
  s.run_state = swarm_RUN_RUNNING;
  SD_CHECK(!acodec_run_ended(&s) && !acodec_run_out(&s));
  s.run_state = swarm_RUN_OUT;
  SD_CHECK(!acodec_run_ended(&s) && acodec_run_out(&s));
  s.run_state = swarm_RUN_ENDED;
  SD_CHECK(acodec_run_ended(&s) && !acodec_run_out(&s));
  static fsw_in in;
  s.run_state = swarm_RUN_RUNNING;
  s.dropped = 1;
  s.tick = 5;
  acodec_sensors_decode(&s, &in);
  SD_CHECK(in.dropped == 1 && in.tick == 5);
  s.dropped = 0;
  acodec_sensors_decode(&s, &in);
  SD_CHECK(in.dropped == 0);
}

SD_TEST_MAIN(SD_CASE(acodec_modes), SD_CASE(acodec_plan_tasks), SD_CASE(acodec_plan_role), SD_CASE(acodec_samples),
             SD_CASE(acodec_run_states))
