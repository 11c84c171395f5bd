/* campaign_cmd.h — `swarmdock campaign` (docs/campaign.md): the command
 * line and the wiring of campaign.h's parts. */
#ifndef SD_CAMPAIGN_CMD_H
#define SD_CAMPAIGN_CMD_H

#include <stdio.h>

/* argv[1] is "campaign"; the process's exit code (docs/campaign.md). */
int campaign_cmd(int argc, char **argv);
void campaign_usage(FILE *f);

#endif
