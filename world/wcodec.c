/* wcodec.c — the world's wire codes and samples (wcodec.h). */
#include "wcodec.h"

#include <string.h>

uint8_t wcodec_run_state(int ended) { return ended ? swarm_RUN_ENDED : swarm_RUN_RUNNING; }

int32_t wcodec_target_kind(int32_t sens_kind) {
  switch (sens_kind) {
  case SENS_TARGET_BUS: return swarm_TARGET_BUS;
  case SENS_TARGET_TIP: return swarm_TARGET_TIP;
  }
  return -1;
}

int32_t wcodec_cam(int32_t cam) {
  switch (cam) {
  case SENS_CAM_PLUS_X: return swarm_CAM_PLUS_X;
  case SENS_CAM_MINUS_X: return swarm_CAM_MINUS_X;
  case SENS_CAM_EHS0: return swarm_CAM_EHS0;
  case SENS_CAM_EHS1: return swarm_CAM_EHS1;
  case SENS_CAM_EHS2: return swarm_CAM_EHS2;
  case SENS_CAM_EHS3: return swarm_CAM_EHS3;
  }
  return -1;
}

const char *wcodec_event_kind(wev_kind kind) {
  static const char *const names[WEV_N_KINDS] = {
      [WEV_AGENT_JOINED] = "agent_joined",   [WEV_AGENT_LOST] = "agent_lost",
      [WEV_AGENT_REJOINED] = "agent_rejoined", [WEV_COMMAND_REJECTED] = "command_rejected",
      [WEV_CAPTURE] = "capture",             [WEV_LATCH] = "latch",
      [WEV_BREAKAWAY] = "breakaway",         [WEV_UNLATCH] = "unlatch",
      [WEV_COLLISION] = "collision",         [WEV_RUN_END] = "run_end",
      [WEV_FAULT_INJECTED] = "fault_injected", [WEV_FAULT_CLEARED] = "fault_cleared",
      [WEV_REPLAN_DUE] = "replan_due",         [WEV_REPLAN_IN_FORCE] = "replan_in_force",
      [WEV_BUILD_REFUSED] = "build_refused"};
  return (unsigned)kind < WEV_N_KINDS && names[kind] ? names[kind] : "unknown";
}

void wcodec_command(const swarm_Command *c, roster_cmd *cmd, int32_t *tasks_done) {
  memset(cmd, 0, sizeof *cmd);
  for (int k = 0; k < 3; k++) {
    cmd->act.force_B[k] = c->force_B[k];
    cmd->act.torque_B[k] = c->torque_B[k];
  }
  *tasks_done = c->tasks_done;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
    cmd->ehs[p].braked = c->ehs_braked[p] != 0;
    cmd->ehs[p].f_y_N = c->ehs_f_y_N[p];
    cmd->ehs[p].tau2_Nm = c->ehs_tau2_Nm[p];
    cmd->ehs[p].tau3_Nm = c->ehs_tau3_Nm[p];
    cmd->coil_A[p] = c->coil_i_A[p];
  }
}

void wcodec_sensors(swarm_Sensors *m, int32_t agent, int64_t tick, int64_t t_ns, int ended,
                   const sample_sens_out *s, swarm_VisionTarget vis[SENS_VISION_MAX]) {
  memset(m, 0, sizeof *m);
  m->agent = agent;
  m->tick = tick;
  m->t_ns = t_ns;
  m->run_state = wcodec_run_state(ended);
  m->truth_valid = (uint8_t)s->truth_valid;
  memcpy(m->r_LVLH, s->r_L, sizeof m->r_LVLH);
  memcpy(m->v_LVLH, s->v_L, sizeof m->v_LVLH);
  memcpy(m->q_LVLH_B, s->q_LB, sizeof m->q_LVLH_B);
  memcpy(m->omega_B, s->w_B, sizeof m->omega_B);
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
    m->ehs_q3_rad[p] = s->ehs_q3_rad[p];
    m->ehs_q2_rad[p] = s->ehs_q2_rad[p];
    m->ehs_y_m[p] = s->ehs_y_m[p];
    m->ehs_q3d_radps[p] = s->ehs_q3d_radps[p];
    m->ehs_q2d_radps[p] = s->ehs_q2d_radps[p];
    m->ehs_yd_mps[p] = s->ehs_yd_mps[p];
  }
  memcpy(m->wheel_h_B, s->wheel_h_B, sizeof m->wheel_h_B);
  const sens_out *o = &s->o; /* all zero (not valid) unless measured */
  m->gnss_valid = (uint8_t)o->gnss.valid;
  m->gnss_t_ns = o->gnss.t_ns;
  memcpy(m->gnss_r_LVLH, o->gnss.r_L, sizeof m->gnss_r_LVLH);
  memcpy(m->gnss_v_LVLH, o->gnss.v_L, sizeof m->gnss_v_LVLH);
  m->gyro_valid = (uint8_t)o->gyro.valid;
  memcpy(m->gyro_B, o->gyro.w_B, sizeof m->gyro_B);
  m->star_valid = (uint8_t)o->star.valid;
  memcpy(m->star_q_LVLH_B, o->star.q_LB, sizeof m->star_q_LVLH_B);
  m->mag_valid = (uint8_t)o->mag.valid;
  memcpy(m->mag_B_T, o->mag.b_B_T, sizeof m->mag_B_T);
  const int nv = o->vision.valid ? o->vision.n : 0;
  for (int k = 0; k < nv; k++) {
    vis[k].owner = o->vision.m[k].owner;
    vis[k].kind = wcodec_target_kind(o->vision.m[k].kind);
    vis[k].port = o->vision.m[k].port;
    vis[k].cam = wcodec_cam(o->vision.m[k].cam);
    memcpy(vis[k].p_B, o->vision.m[k].p_B, sizeof vis[k].p_B);
    vis[k].sigma_m = o->vision.m[k].sigma_m;
  }
  m->vision._buffer = vis;
  m->vision._length = m->vision._maximum = (uint32_t)nv;
  m->vision._release = false;
  m->vision_dropped = o->vision.valid ? o->vision.n_dropped : 0;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
    m->latched[p] = (uint8_t)s->latched[p];
    m->latch_peer[p] = s->latch_peer[p];
    m->latch_peer_port[p] = s->latch_peer_port[p];
    m->coil_i_A[p] = s->coil_i_A[p];
    m->tip_dist_m[p] = s->tip_dist_m[p];
  }
}

void wcodec_sensors_empty(swarm_Sensors *m, int32_t agent, int64_t tick, int64_t t_ns, int out) {
  memset(m, 0, sizeof *m);
  m->agent = agent;
  m->tick = tick;
  m->t_ns = t_ns;
  m->run_state = out ? swarm_RUN_OUT : swarm_RUN_RUNNING;
  m->dropped = out ? 0 : 1;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
    m->latch_peer_port[p] = -1;
    m->tip_dist_m[p] = -1.0;
  }
  m->vision._buffer = NULL;
  m->vision._length = m->vision._maximum = 0;
  m->vision._release = false;
}

void wcodec_truth(swarm_Truth *m, int32_t agent, int64_t tick, int64_t t_ns, int live,
                 const sample_truth_out *t, uint64_t digest, double loop_wall_s, double physics_wall_s) {
  memset(m, 0, sizeof *m);
  m->agent = agent;
  m->tick = tick;
  m->t_ns = t_ns;
  m->live = live != 0;
  memcpy(m->r_LVLH, t->r_L, sizeof m->r_LVLH);
  memcpy(m->v_LVLH, t->v_L, sizeof m->v_LVLH);
  memcpy(m->q_LVLH_B, t->q_LB, sizeof m->q_LVLH_B);
  memcpy(m->omega_B, t->w_B, sizeof m->omega_B);
  memcpy(m->force_B, t->force_B, sizeof m->force_B);
  memcpy(m->torque_B, t->torque_B, sizeof m->torque_B);
  memcpy(m->force_LVLH, t->force_L, sizeof m->force_LVLH);
  memcpy(m->wheel_h_B, t->acc.h_B, sizeof m->wheel_h_B);
  memcpy(m->impulse_LVLH, t->acc.impulse_L, sizeof m->impulse_LVLH);
  memcpy(m->max_force_LVLH, t->acc.max_force_L, sizeof m->max_force_LVLH);
  memcpy(m->max_force_B, t->acc.max_force_B, sizeof m->max_force_B);
  memcpy(m->max_torque_B, t->acc.max_torque_B, sizeof m->max_torque_B);
  m->delta_v_mps = t->acc.delta_v_mps;
  m->propellant_kg = t->acc.propellant_kg;
  m->saturated_s = t->acc.saturated_s;
  for (int p = 0; p < VEH_MAX_EHS_PORTS; p++) {
    const sample_truth_port *o = &t->port[p];
    m->ehs_q3_rad[p] = o->q3_rad;
    m->ehs_q2_rad[p] = o->q2_rad;
    m->ehs_x_m[p] = o->x_m;
    m->ehs_y_m[p] = o->y_m;
    m->ehs_xd_mps[p] = o->xd_mps;
    memcpy(m->ehs_tip_LVLH[p], o->tip_L, sizeof m->ehs_tip_LVLH[p]);
    m->ehs_f_y_N[p] = o->drive.f_y_N;
    m->ehs_f_x_N[p] = o->drive.f_x_N;
    m->ehs_tau2_Nm[p] = o->drive.tau2_Nm;
    m->ehs_tau3_Nm[p] = o->drive.tau3_Nm;
    m->ehs_power_W[p] = o->drive.power_W;
    m->ehs_max_f_y_N[p] = o->drive_acc.max_f_y_N;
    m->ehs_max_tau2_Nm[p] = o->drive_acc.max_tau2_Nm;
    m->ehs_max_tau3_Nm[p] = o->drive_acc.max_tau3_Nm;
    m->ehs_max_power_W[p] = o->drive_acc.max_power_W;
    m->ehs_energy_J[p] = o->drive_acc.energy_J;
    m->coil_i_A[p] = o->coil_i_A;
    m->coil_energy_J[p] = o->coil_energy_J;
    memcpy(m->mag_force_LVLH[p], o->mag_force_L, sizeof m->mag_force_LVLH[p]);
    m->latch_peer[p] = o->latch_peer;
    m->latch_peer_port[p] = o->latch_peer_port;
    m->latch_load_N[p] = o->latch_load_N;
    m->latch_max_load_N[p] = o->latch_max_load_N;
  }
  m->collisions = t->collisions;
  m->state_digest = digest;
  m->loop_wall_s = loop_wall_s;
  m->physics_wall_s = physics_wall_s;
}
