/* wev.c — formatting the world's events for their sink. */
#include "wev.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void wev_emitf(const wev_sink *s, wev_kind kind, int32_t agent, const char *fmt, ...) {
  if (s == NULL || s->emit == NULL) return;
  wev e;
  memset(&e, 0, sizeof e);
  e.kind = kind;
  e.agent = agent;
  e.port = e.peer_port = -1;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(e.detail, sizeof e.detail, fmt, ap);
  va_end(ap);
  s->emit(s->ctx, &e);
}

void wev_emit_port(const wev_sink *s, wev_kind kind, int32_t agent, int32_t port, const char *fmt, ...) {
  if (s == NULL || s->emit == NULL) return;
  wev e;
  memset(&e, 0, sizeof e);
  e.kind = kind;
  e.agent = agent;
  e.pair = 1; /* the port travels with the pair's fields; peer 0 none */
  e.port = port;
  e.peer_port = -1;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(e.detail, sizeof e.detail, fmt, ap);
  va_end(ap);
  s->emit(s->ctx, &e);
}

void wev_emit_pair(const wev_sink *s, wev_kind kind, int32_t agent, int32_t port, int32_t peer,
                   int32_t peer_port, const char *fmt, ...) {
  if (s == NULL || s->emit == NULL) return;
  wev e;
  memset(&e, 0, sizeof e);
  e.kind = kind;
  e.agent = agent;
  e.pair = 1;
  e.port = port;
  e.peer = peer;
  e.peer_port = peer_port;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(e.detail, sizeof e.detail, fmt, ap);
  va_end(ap);
  s->emit(s->ctx, &e);
}
