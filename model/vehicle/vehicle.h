/* vehicle.h — one cubesat: paper Table I, the bus and folded-EHS boxes and
 * their mass properties (docs/physics.md, "The vehicle").
 *
 * Ports 0 and 1 sit on the +x face, 2 and 3 on the -x face; 0 and 2 toward
 * +y.  Pure functions, no state.
 */
#ifndef SD_VEHICLE_H
#define SD_VEHICLE_H

#ifdef __cplusplus
extern "C" {
#endif

#define VEH_MAX_EHS_PORTS 4

/* The vehicle: paper Table I plus the actuator models we chose (docs/physics.md,
 * "The vehicle" and "Thrusters and reaction wheels"). */
typedef struct veh_params {
  double bus_mass_kg;         /* 27.7, Table I "total mass (w/o EHS)" */
  double bus_size_m[3];       /* 0.2463 0.2463 0.454, body x y z */
  double ehs_mass_kg;         /* 2.41 per EHS, Table I */
  double ehs_box_m[3];        /* folded box: 0.200 out of the face (body x),
                                 0.12251 along body y, 0.44454 along body z */
  double thrust_max_N;        /* 0.1 per body axis, Table I */
  double torque_max_Nm;       /* 0.2 per body axis (reaction wheels), Table I */
  double wheel_capacity_Nms;  /* 0.5 per body axis: wheel momentum storage */
  double isp_s;               /* 65: cold-gas (butane) thrusters */
  double j1_force_limit_N;    /* 20, Table I "EHS link max. force" */
  double joint_torque_limit_Nm; /* 0.2, Table I "EHS joint max. torque" (J2, J3) */
} veh_params;

/* Mass properties of one cubesat: bus box + `ehs_ports` folded EHS boxes,
 * each a uniform cuboid (docs/physics.md, "The vehicle" places them).
 * mass [kg]; com_B [m] from the bus geometric centre in body axes;
 * I_B [kg m^2] about the COM in body axes (symmetric, full tensor). */
void veh_mass_properties(const veh_params *v, int ehs_ports, double *mass,
                         double com_B[3], double I_B[3][3]);
/* Centre of folded EHS box `port` (0..3) in body axes [m]. */
void veh_ehs_box_centre(const veh_params *v, int port, double c_B[3]);

#ifdef __cplusplus
}
#endif
#endif
