/* json_check.h — a strict JSON well-formedness check for the summary tests
 * (RFC 8259: no NaN, no infinities, no trailing commas).  Test-only. */
#ifndef SD_JSON_CHECK_H
#define SD_JSON_CHECK_H

#include <string.h>

/* A JSON value at *p (RFC 8259: no NaN, no infinities); 1 when well formed. */
static int json_value(const char **p);
static void json_ws(const char **p) {
  while (**p == ' ' || **p == '\n' || **p == '\t' || **p == '\r') (*p)++;
}
static int json_string(const char **p) {
  if (**p != '"') return 0;
  for ((*p)++; **p != '"'; (*p)++) {
    if ((unsigned char)**p < 0x20) return 0;
    if (**p == '\\' && !*++*p) return 0;
  }
  (*p)++;
  return 1;
}
static int json_number(const char **p) {
  const char *s = *p;
  if (*s == '-') s++;
  if (*s < '0' || *s > '9') return 0;
  if (*s == '0') s++;
  else while (*s >= '0' && *s <= '9') s++;
  if (*s == '.') {
    if (*++s < '0' || *s > '9') return 0;
    while (*s >= '0' && *s <= '9') s++;
  }
  if (*s == 'e' || *s == 'E') {
    s++;
    if (*s == '+' || *s == '-') s++;
    if (*s < '0' || *s > '9') return 0;
    while (*s >= '0' && *s <= '9') s++;
  }
  *p = s;
  return 1;
}
static int json_word(const char **p, const char *w) {
  if (strncmp(*p, w, strlen(w)) != 0) return 0;
  *p += strlen(w);
  return 1;
}
static int json_value(const char **p) {
  json_ws(p);
  const char open = **p;
  if (open == '{' || open == '[') {
    const char close = open == '{' ? '}' : ']';
    (*p)++;
    json_ws(p);
    if (**p == close) return (*p)++, 1;
    for (;;) {
      if (open == '{') {
        json_ws(p);
        if (!json_string(p)) return 0;
        json_ws(p);
        if (*(*p)++ != ':') return 0;
      }
      if (!json_value(p)) return 0;
      json_ws(p);
      if (**p == close) return (*p)++, 1;
      if (*(*p)++ != ',') return 0;
    }
  }
  if (open == '"') return json_string(p);
  if (open == 't') return json_word(p, "true");
  if (open == 'f') return json_word(p, "false");
  if (open == 'n') return json_word(p, "null");
  return json_number(p);
}
static int json_valid(const char *text) {
  const char *p = text;
  if (!json_value(&p)) return 0;
  json_ws(&p);
  return *p == '\0';
}

#endif
