/* scn__names.h — private to sd_scenario: the scenario's spellings of its
 * enumerated values, which the parser reads and the emitter writes. */
#ifndef SD_SCN__NAMES_H
#define SD_SCN__NAMES_H

#include "scenario.h"

/* Indexed by the enum value. */
extern const char *const scn_dock_type_names[3];      /* scn_dock_type: tree-child ... */
extern const char *const scn_formation_kind_names[3]; /* scn_formation_kind: none ... */
extern const char *const scn_plane_names[3];          /* scn_formation.plane: xy, yz, xz */

/* `controller:` words in the documented order (pid, gain-scheduled, mpc)
 * and the kind each one is. */
extern const char *const scn_ehs_ctrl_names[3];
extern const scn_ehs_ctrl scn_ehs_ctrl_kinds[3];
const char *scn_ehs_ctrl_name(scn_ehs_ctrl k);

#endif
