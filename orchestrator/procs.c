/* procs.c — starting, reaping and stopping the run's processes (procs.h). */
#include "procs.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

const char *procs_strerror(int err) {
  switch (err) {
#define PROCS_STR_(name, val, str) \
  case (val):                      \
    return (str);
    PROCS_ERRNO_MAP(PROCS_STR_)
#undef PROCS_STR_
  default:
    return "unknown procs error";
  }
}

static double wall_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int procs_init(procs_set *s, size_t cap) {
  if (!s) return PROCS_EINVAL;
  memset(s, 0, sizeof *s);
  s->c = calloc(cap ? cap : 1, sizeof *s->c);
  if (!s->c) return PROCS_ENOMEM;
  s->cap = cap;
  return PROCS_OK;
}

void procs_fini(procs_set *s) {
  if (!s) return;
  free(s->c);
  memset(s, 0, sizeof *s);
}

void procs_find_exe(const char *name, char *out, size_t len) {
  char self[PATH_MAX];
  ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    self[n] = '\0';
    char *slash = strrchr(self, '/');
    if (slash) {
      *slash = '\0';
      if (snprintf(out, len, "%s/%s", self, name) < (int)len && access(out, X_OK) == 0) return;
    }
  }
  snprintf(out, len, "%s", name);
}

void procs_make_tag(char *out, size_t len) {
  struct timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  snprintf(out, len, "sd-%d-%lx", (int)getpid(), (unsigned long)ts.tv_nsec);
}

static pid_t start(char *const argv[], int log_fd) {
  posix_spawn_file_actions_t fa;
  posix_spawnattr_t at;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 1);
  posix_spawn_file_actions_adddup2(&fa, log_fd, 2);
  posix_spawnattr_init(&at);
  /* Own process group: Ctrl-C reaches the orchestrator, which stops the
   * children in order (world first, so it can announce the end). */
  posix_spawnattr_setpgroup(&at, 0);
  sigset_t def;
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);
  posix_spawnattr_setsigdefault(&at, &def);
  posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  pid_t pid;
  int r = posix_spawnp(&pid, argv[0], &fa, &at, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&at);
  return r == 0 ? pid : -1;
}

/* One child more; it counts in the set even when it did not start. */
static int add(procs_set *s, int32_t id, char *const argv[], int log_fd) {
  if (s->n >= s->cap) return PROCS_EFULL;
  procs_child *c = &s->c[s->n++];
  c->id = id;
  c->pid = start(argv, log_fd);
  return c->pid < 0 ? PROCS_ESTART : PROCS_OK;
}

/* The agent's command line (buffers of the caller) into argv[8]. */
static void agent_argv(const procs_params *p, int32_t id, char dom[16], char idb[16], char *argv[8]) {
  snprintf(dom, 16, "%u", p->domain);
  snprintf(idb, 16, "%d", id);
  char *a[] = {(char *)p->agent_exe, "--id", idb, "--domain", dom, "--tag", (char *)p->tag, NULL};
  memcpy(argv, a, sizeof a);
}

int procs_start_agent(procs_set *s, const procs_params *p, int32_t id) {
  if (!s || !p) return PROCS_EINVAL;
  char dom[16], idb[16], *argv[8];
  agent_argv(p, id, dom, idb, argv);
  return add(s, id, argv, p->log_fd);
}

int procs_start_swarm(procs_set *s, const procs_params *p, const int32_t *agent_ids, size_t n_agents) {
  if (!s || !p || (n_agents && !agent_ids)) return PROCS_EINVAL;
  char dom[16];
  snprintf(dom, sizeof dom, "%u", p->domain);
  char *wargv[] = {(char *)p->world_exe, "--domain", dom, "--tag", (char *)p->tag,
                   p->realtime ? "--realtime" : NULL, NULL};
  int r = add(s, 0, wargv, p->log_fd);
  for (size_t i = 0; i < n_agents && r == PROCS_OK; i++) r = procs_start_agent(s, p, agent_ids[i]);
  return r;
}

size_t procs_find_agent(const procs_set *s, int32_t id) {
  if (!s || id <= 0) return s ? s->n : 0;
  for (size_t i = s->n; i-- > 0;) {
    const procs_child *c = &s->c[i];
    if (c->id == id && c->pid > 0 && !c->exited && !c->killed) return i;
  }
  return s->n;
}

int procs_signal_agent(procs_set *s, int32_t id, int sig) {
  const size_t i = procs_find_agent(s, id);
  if (!s || i >= s->n) return PROCS_ENOPROC;
  procs_child *c = &s->c[i];
  if (kill(c->pid, sig) != 0) return PROCS_ENOPROC;
  if (sig == SIGKILL) c->killed = 1;
  if (sig == SIGSTOP) c->stopped = 1;
  if (sig == SIGCONT) c->stopped = 0;
  return PROCS_OK;
}

void procs_step(procs_set *s) {
  for (size_t i = 0; i < s->n; i++) {
    procs_child *c = &s->c[i];
    if (c->exited || c->pid <= 0) continue;
    int st;
    pid_t p = waitpid(c->pid, &st, WNOHANG);
    if (p == c->pid) {
      c->exited = 1;
      c->status = st;
    }
  }
}

int procs_exit_code(const procs_set *s, size_t i) {
  if (i >= s->n || !s->c[i].exited) return -1;
  return WIFEXITED(s->c[i].status) ? WEXITSTATUS(s->c[i].status) : -1;
}

void procs_signal_stop(procs_set *s, size_t i) {
  if (i >= s->n || s->c[i].pid <= 0 || s->c[i].exited) return;
  kill(s->c[i].pid, SIGTERM);
  /* a stopped process keeps SIGTERM pending until it runs again */
  if (s->c[i].stopped && kill(s->c[i].pid, SIGCONT) == 0) s->c[i].stopped = 0;
}

void procs_stop(procs_set *s, double grace_s) {
  for (size_t i = 0; i < s->n; i++) procs_signal_stop(s, i);
  double t0 = wall_s();
  for (;;) {
    procs_step(s);
    size_t alive = 0;
    for (size_t i = 0; i < s->n; i++) alive += s->c[i].pid > 0 && !s->c[i].exited;
    if (alive == 0) return;
    if (wall_s() - t0 > grace_s) break;
    usleep(20000);
  }
  for (size_t i = 0; i < s->n; i++)
    if (s->c[i].pid > 0 && !s->c[i].exited) kill(s->c[i].pid, SIGKILL);
  for (size_t i = 0; i < s->n; i++)
    if (s->c[i].pid > 0 && !s->c[i].exited) {
      waitpid(s->c[i].pid, &s->c[i].status, 0);
      s->c[i].exited = 1;
    }
}
