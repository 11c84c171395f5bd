/* procs.h — the world and agent processes of a run: started, reaped,
 * stopped (docs/architecture.md, "Processes").
 *
 * Each child runs in its own process group with SIGINT and SIGTERM at
 * their defaults, stdin from /dev/null and stdout and stderr into the run's
 * log: Ctrl-C reaches the orchestrator alone, which stops the children in
 * order (the world first, so it can announce the end).  The executables
 * are found beside the orchestrator's own, else on PATH.
 */
#ifndef SD_PROCS_H
#define SD_PROCS_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#define PROCS_ERRNO_MAP(X)                                        \
  X(PROCS_OK, 0, "ok")                                            \
  X(PROCS_EINVAL, -1, "invalid argument (null pointer)")          \
  X(PROCS_ENOMEM, -2, "out of memory")                            \
  X(PROCS_EFULL, -3, "more children than the set was made for")   \
  X(PROCS_ESTART, -4, "cannot start the process")                \
  X(PROCS_ENOPROC, -5, "no running process of that agent")

typedef enum procs_err {
#define PROCS_ENUM_(name, val, str) name = (val),
  PROCS_ERRNO_MAP(PROCS_ENUM_)
#undef PROCS_ENUM_
} procs_err;

/* Text of a return code; "unknown procs error" for anything else. */
const char *procs_strerror(int err);

typedef struct procs_child {
  pid_t pid;
  int32_t id;      /* 0 = the world, else the agent's id */
  int status;      /* waitpid status once exited */
  int exited;
  int stopped;     /* SIGSTOP sent by procs_signal_agent and no SIGCONT since */
  int killed;      /* SIGKILL sent by procs_signal_agent: its death is expected, not a failure */
} procs_child;

typedef struct procs_set {
  procs_child *c;  /* c[0] the world once started */
  size_t n, cap;
} procs_set;

/* The swarm's command lines: world and agents on domain, with the run's
 * discovery tag. */
typedef struct procs_params {
  const char *world_exe, *agent_exe; /* procs_find_exe */
  uint32_t domain;
  const char *tag;
  int realtime;    /* the world paces to the wall clock */
  int log_fd;      /* stdout and stderr of every child */
} procs_params;

/* Room for cap children; PROCS_ENOMEM. */
int procs_init(procs_set *s, size_t cap);
/* name beside this executable when it is there, else the bare name (PATH). */
void procs_find_exe(const char *name, char *out, size_t len);
/* The run's discovery tag ("sd-<pid>-<clock>"): parallel runs on one
 * domain never match. */
void procs_make_tag(char *out, size_t len);
/* Start the world, then one agent per id; stops at the first that cannot
 * be started (PROCS_ESTART, errno as the failure left it). */
int procs_start_swarm(procs_set *s, const procs_params *p, const int32_t *agent_ids, size_t n_agents);
/* Start one more agent process with the command line procs_start_swarm
 * gives agent `id` (a restart: a fresh process, nothing carried over);
 * PROCS_EFULL, PROCS_ESTART. */
int procs_start_agent(procs_set *s, const procs_params *p, int32_t id);
/* The newest child of agent `id` (> 0) that has not exited (nor been
 * killed by procs_signal_agent); s->n when none. */
size_t procs_find_agent(const procs_set *s, int32_t id);
/* Send sig to procs_find_agent's child of `id`: SIGKILL marks it killed
 * (procs_find_agent no longer returns it), SIGSTOP marks it stopped,
 * SIGCONT unmarks it.  PROCS_ENOPROC when it has none or the signal
 * cannot be sent. */
int procs_signal_agent(procs_set *s, int32_t id, int sig);
/* Reap what has exited (never blocks). */
void procs_step(procs_set *s);
/* Child i's exit code; -1 while running or killed by a signal. */
int procs_exit_code(const procs_set *s, size_t i);
/* Send SIGTERM to child i when it runs (and SIGCONT after it when it is
 * stopped, so that it can act on it). */
void procs_signal_stop(procs_set *s, size_t i);
/* SIGTERM to all, up to grace_s of wall time for them to exit, then SIGKILL. */
void procs_stop(procs_set *s, double grace_s);
void procs_fini(procs_set *s);

#endif
