/*
   optfile.c: the check of the options sources before PetscInitialize().

   PetscInitialize() reads options from the files read by default (~/.petscrc, ./.petscrc,
   ./petscrc unless -skip_petscrc is on the command line), the PETSC_OPTIONS environment variable
   and the command line, and every -options_file and -options_file_yaml these name. On bad input
   it crashes (a file that includes itself recurses until the stack is gone; "-options_file" as
   the last word of PETSC_OPTIONS or of a file passes a NULL name; "${" without "}" in a file
   name), blocks (a FIFO), or prints a 20-line traceback before any error handler of the program
   can be pushed. This file parses the same sources with PETSc 3.18's grammar (PetscOptionsInsert(),
   PetscOptionsInsertArgs(), PetscOptionsInsertString(), PetscOptionsInsertFilePetsc(),
   PetscOptionsValidKey(), PetscTokenFind() in src/sys/objects/options.c and src/sys/utils/str.c)
   and refuses what PETSc would refuse or misread, with one line that names the source (file and
   line), what is wrong and what is allowed. It only checks: PETSc reads everything again.

   A few things PETSc accepts are refused too, because PETSc reads them as something else than
   what was written: '=' between a name and its value (-pic_ppc=5 is an option "pic_ppc=5"), a
   '#' inside quotes (it starts a comment), a '"' inside a value, control characters and NUL
   bytes (binary data), a byte-order mark, and words on the command line or in PETSC_OPTIONS
   that are neither an option nor the value of one (PETSc skips them).
*/
#include <petscsys.h>
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>
#include <unistd.h>
#include "optfile.h"

#define MAX_DEPTH    16                 /* options files read inside one another */
#define MAX_BYTES    (16 * 1024 * 1024) /* the size of one options file */
#define MAX_PREFIXES 25                 /* MAXPREFIXES of PETSc's options.c */
#define MAX_ALIASES  25                 /* MAXALIASES of PETSc's options.c */
#define MAX_TOKENS   64                 /* words of a line looked at (PETSc: 4) */
#define SHOW_MAX     80                 /* characters of a line quoted in a message */

typedef struct {
  dev_t       dev;
  ino_t       ino;
  const char *name; /* as it was given */
  const char *note; /* how it came to be read, e.g. " (read at start-up ...)", or "" */
  long        line; /* the line being checked */
} Level;

typedef struct {
  char  *msg;
  size_t len;
  Level  level[MAX_DEPTH];
  int    depth;    /* levels in use */
  int    prefixes; /* -prefix_push minus -prefix_pop so far */
  int    aliases;  /* alias lines so far */
} Checker;

/* ---- the files read ----------------------------------------------------------------------- */

/* every options file the check read (also a YAML one), for CLIOptionsFileRead(): a run must not
   write its output over one of them */
typedef struct {
  dev_t dev;
  ino_t ino;
  char *name; /* as it was given */
  char *opt;  /* the option that named it; NULL: read by default */
} ReadFile;
static ReadFile *readfiles;
static size_t    nread, capread;

static void NoteRead(const struct stat *st, const char *name, const char *opt)
{
  for (size_t i = 0; i < nread; i++)
    if (readfiles[i].dev == st->st_dev && readfiles[i].ino == st->st_ino) return;
  if (nread == capread) {
    size_t    cap = capread ? 2 * capread : 8;
    ReadFile *r   = (ReadFile *)realloc(readfiles, cap * sizeof(ReadFile));
    if (!r) return;
    readfiles = r;
    capread   = cap;
  }
  readfiles[nread].dev  = st->st_dev;
  readfiles[nread].ino  = st->st_ino;
  readfiles[nread].name = strdup(name);
  readfiles[nread].opt  = opt ? strdup(opt) : NULL;
  if (readfiles[nread].name) nread++;
}

const char *CLIOptionsFileRead(dev_t dev, ino_t ino, const char **opt)
{
  for (size_t i = 0; i < nread; i++) {
    if (readfiles[i].dev == dev && readfiles[i].ino == ino) {
      if (opt) *opt = readfiles[i].opt;
      return readfiles[i].name;
    }
  }
  return NULL;
}

/* ---- strings ------------------------------------------------------------------------------ */

/* the strings made for messages (only on the way to a failure, and one per file read), freed
   at the end */
static char **kept;
static size_t nkept, capkept;

static const char *Keep(char *s)
{
  if (!s) return "";
  if (nkept == capkept) {
    size_t cap = capkept ? 2 * capkept : 64;
    char **k   = (char **)realloc(kept, cap * sizeof(char *));
    if (!k) {
      free(s);
      return "";
    }
    kept    = k;
    capkept = cap;
  }
  kept[nkept++] = s;
  return s;
}

static void FreeKept(void)
{
  for (size_t i = 0; i < nkept; i++) free(kept[i]);
  free(kept);
  kept  = NULL;
  nkept = capkept = 0;
}

static const char *Format(const char *fmt, ...)
{
  va_list ap;
  int     n;
  char   *s;

  va_start(ap, fmt);
  n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  if (n < 0 || !(s = (char *)malloc((size_t)n + 1))) return "";
  va_start(ap, fmt);
  (void)vsnprintf(s, (size_t)n + 1, fmt, ap);
  va_end(ap);
  return Keep(s);
}

/* s fit for a one-line message: control characters (and with all, every byte outside printable
   ASCII) as \xNN; with max, at most max characters of s and "..." */
static const char *Show(const char *s, size_t max, int all)
{
  size_t n = strlen(s), k = 0;
  char  *o;

  if (max && n > max) n = max;
  if (!(o = (char *)malloc(4 * n + 4))) return "";
  for (size_t i = 0; i < n; i++) {
    unsigned char u = (unsigned char)s[i];
    if (u < 0x20 || u == 0x7f || (all && u > 0x7f)) k += (size_t)sprintf(o + k, "\\x%02x", u);
    else o[k++] = (char)u;
  }
  if (n < strlen(s)) {
    memcpy(o + k, "...", 3);
    k += 3;
  }
  o[k] = 0;
  return Keep(o);
}

#define NAME(s) Show((s), 0, 0)        /* a file name: whole */
#define TEXT(s) Show((s), SHOW_MAX, 1) /* words of a line: cut */

static int Fail(Checker *c, const char *fmt, ...)
{
  va_list ap;

  va_start(ap, fmt);
  (void)vsnprintf(c->msg, c->len, fmt, ap);
  va_end(ap);
  return 1;
}

/* where the line being checked is, ending in ": ", or "" for the command line */
static const char *Where(Checker *c)
{
  const Level *l;

  if (!c->depth) return "";
  l = &c->level[c->depth - 1];
  if (c->depth == 1) return Format("options file '%s'%s line %ld: ", NAME(l->name), l->note, l->line);
  return Format("options file '%s' (included by '%s' line %ld) line %ld: ", NAME(l->name), NAME(l[-1].name), l[-1].line, l->line);
}

/* ---- PETSc's grammar ---------------------------------------------------------------------- */

/* PetscOptionsValidKey(): '-' or '--', a letter, and not a number such as -inf */
static int ValidKey(const char *key)
{
  char *end;

  if (!key || key[0] != '-') return 0;
  if (key[1] == '-') key++;
  if (!isalpha((unsigned char)key[1])) return 0;
  (void)strtod(key, &end);
  if (end != key && !(*end == '_' || isalnum((unsigned char)*end))) return 0;
  return 1;
}

static int IsNumber(const char *s)
{
  char *end;

  (void)strtod(s, &end);
  return end != s && !*end;
}

/* PetscTokenFind(): the next word of *cur separated by sep, or a "quoted" word (without the
   quotes); NULL at the end. Cuts the string. *quoted: the word was quoted. */
static char *NextToken(char **cur, char sep, int *quoted)
{
  char *ptr = *cur, *res = ptr, term = sep;

  *quoted = 0;
  if (!ptr || !*ptr) return NULL;
  if (*ptr == '"') {
    term    = '"';
    *quoted = 1;
    res++;
    ptr++;
  }
  for (;;) {
    if (*ptr == term) {
      *ptr++ = 0;
      while (*ptr == sep) ptr++;
      *cur = ptr;
      break;
    }
    if (!*ptr) {
      *cur = NULL;
      break;
    }
    ptr++;
  }
  return res;
}

static int Is(const char *key, const char *name)
{
  return !strcasecmp(key, name);
}

/* the '=' message: "-a=1", "-a= 1", "-a =1", "-a = 1" */
static int FailEquals(Checker *c, const char *where, const char *shown, const char *key, const char *next, const char *after)
{
  const char *eq = strchr(key, '='), *value;
  const char *name;

  if (eq) {
    name  = Format("%.*s", (int)(eq - key), key);
    value = eq[1] ? eq + 1 : next;
  } else {
    name  = key;
    value = next && next[1] ? next + 1 : after;
  }
  return Fail(c, "%s'%s': write the value after the name without '=' (%s%s%s)", where, shown, TEXT(name), value ? " " : "", value ? TEXT(value) : "");
}

/* what PETSc does with an option besides storing it: read a file, push or pop a prefix. value:
   the word after key that PETSc takes as its value (NULL: none). Sets *file for a file to read
   (*yaml: with -options_file_yaml). */
static int Act(Checker *c, const char *where, const char *key, const char *value, const char **file, int *yaml)
{
  *file = NULL;
  *yaml = 0;
  if (Is(key, "-options_file") || Is(key, "-options_file_yaml")) {
    if (!value) return Fail(c, "%s%s needs a file name", where, key);
    *file = value;
    *yaml = Is(key, "-options_file_yaml");
  } else if (Is(key, "-options_string_yaml")) {
    if (!value) return Fail(c, "%s%s needs a value (options in YAML)", where, key);
  } else if (Is(key, "-prefix_push")) {
    char *k;
    int   valid;

    if (!value) return Fail(c, "%s-prefix_push needs a prefix (a name without a leading '-')", where);
    if (!(k = (char *)malloc(strlen(value) + 2))) return Fail(c, "%sout of memory", where);
    k[0] = '-';
    strcpy(k + 1, value);
    valid = ValidKey(k) || (c->prefixes > 0 && isdigit((unsigned char)value[0]));
    free(k);
    if (!valid) return Fail(c, "%s-prefix_push '%s': a prefix starts with a letter%s (no leading '-')", where, TEXT(value), c->prefixes ? " or a digit" : "");
    if (c->prefixes >= MAX_PREFIXES) return Fail(c, "%s-prefix_push '%s': more than %d prefixes pushed: PETSc keeps at most %d", where, TEXT(value), MAX_PREFIXES, MAX_PREFIXES);
    c->prefixes++;
  } else if (Is(key, "-prefix_pop")) {
    if (!c->prefixes) return Fail(c, "%s-prefix_pop without a -prefix_push before it", where);
    c->prefixes--;
  }
  return 0;
}

/* ---- files -------------------------------------------------------------------------------- */

static int EndsWith(const char *s, const char *tail)
{
  size_t n = strlen(s), m = strlen(tail);
  return n >= m && !strcmp(s + n - m, tail);
}

/* The name PETSc opens for name (PetscStrreplace(): ${PETSC_DIR}, ${HOMEDIRECTORY}, ... and
   ${VARIABLE} of the environment; PetscFixFilename(): '\' as '/'), in *out (malloc'd). *out NULL:
   the name has ${DISPLAY} or ${HOSTNAME}, which PETSc knows only once initialised; the file is
   then not checked. (PETSc would look a ${NAME} up as an option -name first: not done here.) */
static int ExpandName(Checker *c, const char *where, const char *what, const char *name, char **out)
{
  size_t      cap = strlen(name) + 1, n = 0;
  char       *s = (char *)malloc(cap);
  const char *p = name;

  *out = NULL;
  if (!s) return Fail(c, "%sout of memory", where);
  while (*p) {
    const char *value = NULL, *close;
    char        cwd[PETSC_MAX_PATH_LEN];
    size_t      m;

    if (p[0] != '$' || p[1] != '{') {
      s[n++] = *p == '\\' ? '/' : *p;
      p++;
      continue;
    }
    if (!(close = strchr(p + 2, '}'))) {
      free(s);
      return Fail(c, "%s%s '%s': '${' without a closing '}' (${NAME} in a file name stands for the environment variable NAME)", where, what, NAME(name));
    }
    {
      const char *var = Format("%.*s", (int)(close - p - 2), p + 2);
      if (!strcmp(var, "PETSC_ARCH")) value = PETSC_ARCH;
      else if (!strcmp(var, "PETSC_DIR")) value = PETSC_DIR;
      else if (!strcmp(var, "PETSC_LIB_DIR")) value = getenv("PETSC_LIB_DIR") ? getenv("PETSC_LIB_DIR") : PETSC_LIB_DIR;
      else if (!strcmp(var, "HOMEDIRECTORY")) value = getenv("HOME") ? getenv("HOME") : "";
      else if (!strcmp(var, "WORKINGDIRECTORY")) value = getcwd(cwd, sizeof(cwd)) ? cwd : "";
      else if (!strcmp(var, "USERNAME")) value = getenv("USER") ? getenv("USER") : "Unknown";
      else if (!strcmp(var, "DISPLAY") || !strcmp(var, "HOSTNAME")) {
        free(s);
        return 0;
      } else if (!(value = getenv(var))) {
        free(s);
        return Fail(c, "%s%s '%s': no environment variable %s for ${%s} (${NAME} in a file name stands for the environment variable NAME)", where, what, NAME(name), NAME(var), NAME(var));
      }
    }
    m = strlen(value);
    if (n + m + strlen(close + 1) + 1 > cap) {
      char *t;
      cap = n + m + strlen(close + 1) + 1;
      if (!(t = (char *)realloc(s, cap))) {
        free(s);
        return Fail(c, "%sout of memory", where);
      }
      s = t;
    }
    for (size_t i = 0; i < m; i++) s[n++] = value[i] == '\\' ? '/' : value[i];
    p = close + 1;
  }
  s[n] = 0;
  if (n >= PETSC_MAX_PATH_LEN) {
    free(s);
    return Fail(c, "%s%s '%s': the name is %zu characters long: PETSc takes file names of at most %d", where, what, NAME(name), n, PETSC_MAX_PATH_LEN - 1);
  }
  *out = s;
  return 0;
}

static int CheckFile(Checker *c, const char *where, const char *opt, const char *given, int yaml, int required, const char *note);

/* the words of a line of an options file (PetscOptionsInsertFilePetsc()): line without its
   comment, blanks as ' '; text: the line as written, for messages */
static int CheckWords(Checker *c, char *line, const char *text, char **file, int *yaml)
{
  char       *tok[MAX_TOKENS], *cur = line;
  const char *inc = NULL;
  int         q[MAX_TOKENS], ntok;

#define WHERE Where(c)
#define SHOWN TEXT(text)
  tok[0] = NextToken(&cur, ' ', &q[0]);
  if (tok[0] && !tok[0][0]) tok[0] = NextToken(&cur, ' ', &q[0]); /* the line began with blanks */
  if (!tok[0]) return 0;
  for (ntok = 1; ntok < MAX_TOKENS && (tok[ntok] = NextToken(&cur, ' ', &q[ntok])); ntok++) {}

  if (tok[0][0] == '-') {
    if (strchr(tok[0], '=') || (ntok > 1 && !q[1] && tok[1][0] == '=')) return FailEquals(c, WHERE, SHOWN, tok[0], ntok > 1 ? tok[1] : NULL, ntok > 2 ? tok[2] : NULL);
    if (!ValidKey(tok[0])) {
      if (IsNumber(tok[0])) return Fail(c, "%s'%s' is a number, not an option: a value goes on the line of its option (-name value)", WHERE, TEXT(tok[0]));
      return Fail(c, "%s'%s' is not an option name: a name is '-' and a letter, then letters, digits or '_' (e.g. -pic_ppc)", WHERE, TEXT(tok[0]));
    }
    for (int k = 1; k < ntok; k++)
      if (ValidKey(tok[k])) return Fail(c, "%stwo options on one line ('%s'): one option per line", WHERE, SHOWN);
    if (ntok > 2) return Fail(c, "%s'%s': more than one value for %s: one option and at most one value per line (quote a value with blanks: %s \"a b\")", WHERE, SHOWN, TEXT(tok[0]), TEXT(tok[0]));
    if (ntok > 1 && strchr(tok[1], '"')) return Fail(c, "%s'%s': a '\"' inside a value: quotes go around a whole value (%s \"a b\")", WHERE, SHOWN, TEXT(tok[0]));
    if (Act(c, WHERE, tok[0], ntok > 1 ? tok[1] : NULL, &inc, yaml)) return 1;
    if (inc && !(*file = strdup(inc))) return Fail(c, "%sout of memory", WHERE);
    return 0;
  }
  if (Is(tok[0], "alias")) {
    if (ntok != 3 || !ValidKey(tok[1]) || !ValidKey(tok[2])) return Fail(c, "%s'%s': an alias line is 'alias -newname -oldname' (two option names)", WHERE, SHOWN);
    if (++c->aliases > MAX_ALIASES) return Fail(c, "%s'%s': more than %d alias lines: PETSc keeps at most %d", WHERE, SHOWN, MAX_ALIASES, MAX_ALIASES);
    return 0;
  }
  {
    const char *hint = "";
    if (isalpha((unsigned char)tok[0][0]) && strchr(tok[0], '_')) { /* a name without its '-' */
      const char *k = Format("-%s", tok[0]);
      if (ValidKey(k) && !strchr(k, '=')) hint = Format(" (did you mean '%s'?)", TEXT(k));
    }
    return Fail(c, "%s'%s' is not an option%s: lines are '-name [value]' or 'alias -newname -oldname', '#' starts a comment", WHERE, TEXT(tok[0]), hint);
  }
#undef WHERE
#undef SHOWN
}

/* one line of an options file, n bytes (may hold NUL bytes). Sets *file (malloc'd) to a file
   that the line asks to read. */
static int CheckLine(Checker *c, char *line, size_t n, long lineno, char **file, int *yaml)
{
  char *hash, *trim, *end, *text;
  int   err;

  *file = NULL;
  if (memchr(line, 0, n)) return Fail(c, "%scontains a NUL byte (binary data?): an options file is text, one '-name [value]' per line", Where(c));
  if (lineno == 1 && n >= 3 && !memcmp(line, "\xef\xbb\xbf", 3)) return Fail(c, "%sstarts with a byte-order mark (bytes ef bb bf): save the file as plain text without it", Where(c));
  if (n && line[n - 1] == '\n') line[--n] = 0;
  /* PETSc cuts the line at the first '#', inside quotes too */
  if ((hash = strchr(line, '#'))) {
    int quotes = 0;
    for (char *p = line; p < hash; p++) quotes += *p == '"';
    if (quotes % 2) return Fail(c, "%s'%s': a '#' inside quotes starts a comment all the same: leave '#' out of values", Where(c), TEXT(line));
    *hash = 0;
  }
  for (char *p = line; *p; p++) {
    unsigned char u = (unsigned char)*p;
    if (u == '\t' || u == '\r') *p = ' ';
    else if (u < 0x20 || u == 0x7f) return Fail(c, "%scontains the control character 0x%02x (binary data?): an options file is text, one '-name [value]' per line", Where(c), u);
  }
  for (trim = line; *trim == ' '; trim++) {}
  if (!*trim) return 0; /* blank or a comment */
  for (end = trim + strlen(trim); end > trim && end[-1] == ' '; end--) {}
  if (!(text = strndup(trim, (size_t)(end - trim)))) return Fail(c, "%sout of memory", Where(c));
  err = CheckWords(c, line, text, file, yaml);
  free(text);
  return err;
}

/* the lines of an open options file, the top level of c */
static int CheckLines(Checker *c, FILE *fp, const char *what)
{
  Level  *l    = &c->level[c->depth - 1];
  char   *line = NULL;
  size_t  cap = 0, total = 0;
  ssize_t n;

  for (l->line = 1; (n = getline(&line, &cap, fp)) >= 0; l->line++) {
    char *file = NULL;
    int   yaml = 0, err;

    total += (size_t)n;
    if (total > MAX_BYTES) {
      free(line);
      return Fail(c, "%s '%s'%s is more than %d MiB: an options file is at most %d MiB (is it the right file?)", what, NAME(l->name), l->note, MAX_BYTES >> 20, MAX_BYTES >> 20);
    }
    if (CheckLine(c, line, (size_t)n, l->line, &file, &yaml)) {
      free(line);
      return 1;
    }
    if (!file) continue;
    free(line); /* a file of long lines is not held at every level */
    line = NULL;
    cap  = 0;
    err  = CheckFile(c, Where(c), yaml ? "-options_file_yaml" : "-options_file", file, yaml, 1, "");
    free(file);
    if (err) return 1;
  }
  free(line);
  if (ferror(fp)) return Fail(c, "cannot read %s '%s'%s: %s", what, NAME(l->name), l->note, strerror(errno));
  return 0;
}

/* The file given (by opt in the source where; opt NULL: a file read by default, with note):
   a regular file (not a FIFO: PETSc would wait on it; /dev/null is fine) of at most MAX_BYTES,
   readable, not being read already (an options file that includes itself), and its lines.
   yaml: read as YAML (only opened). required 0: a missing file (or a directory, as PETSc) is
   fine. */
static int CheckFile(Checker *c, const char *where, const char *opt, const char *given, int yaml, int required, const char *note)
{
  const char *what = opt ? opt : "options file";
  char       *name;
  int         fd, err;
  struct stat st;
  FILE       *fp;

  if (ExpandName(c, where, what, given, &name)) return 1;
  if (!name) return 0;
  /* PetscOptionsFilename(): YAML by a ":yaml" suffix, the extension or the first bytes */
  if (!yaml && EndsWith(name, ":yaml")) {
    name[strlen(name) - 5] = 0;
    yaml                   = 1;
  } else if (!yaml) yaml = EndsWith(name, ".yaml") || EndsWith(name, ".yml") || EndsWith(name, ".json");

  fd = open(name, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    int e = errno;
    free(name);
    if (!required && (e == ENOENT || e == ENOTDIR)) return 0;
    return Fail(c, "%scannot read %s '%s'%s: %s (give a file of options, one per line)", where, what, NAME(given), note, strerror(e));
  }
  if (fstat(fd, &st)) {
    int e = errno;
    close(fd);
    free(name);
    return Fail(c, "%scannot read %s '%s'%s: %s", where, what, NAME(given), note, strerror(e));
  }
  if (S_ISDIR(st.st_mode) && !required) { /* PETSc passes over a directory read by default */
    close(fd);
    free(name);
    return 0;
  }
  if (!S_ISREG(st.st_mode) && !(S_ISCHR(st.st_mode) && st.st_rdev == makedev(1, 3))) {
    const char *kind = S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ? "a FIFO (named pipe)"
                                                         : S_ISCHR(st.st_mode)    ? "a character device"
                                                         : S_ISBLK(st.st_mode)    ? "a block device"
                                                         : S_ISSOCK(st.st_mode)   ? "a socket"
                                                                                  : "a special file";
    close(fd);
    free(name);
    return Fail(c, "%scannot read %s '%s'%s: %s, not a regular file (give a file of options, one per line)", where, what, NAME(given), note, kind);
  }
  if (st.st_size > MAX_BYTES) {
    close(fd);
    free(name);
    return Fail(c, "%s%s '%s'%s is %.1f MiB: an options file is at most %d MiB (is it the right file?)", where, what, NAME(given), note, (double)st.st_size / (1 << 20), MAX_BYTES >> 20);
  }
  if (!yaml) {
    char    head[6] = "";
    ssize_t r       = pread(fd, head, sizeof(head), 0);
    yaml            = (r >= 6 && !memcmp(head, "%YAML ", 6)) || (r >= 3 && !memcmp(head, "---", 3));
  }
  if (S_ISREG(st.st_mode)) NoteRead(&st, given, opt);
  if (yaml) { /* PETSc's YAML parser reads it; its errors are PETSc's */
    close(fd);
    free(name);
    return 0;
  }
  for (int i = 0; i < c->depth; i++) {
    if (c->level[i].dev == st.st_dev && c->level[i].ino == st.st_ino) {
      const char *chain = "";
      for (int j = i; j < c->depth; j++) chain = Format("%s'%s' line %ld -> ", chain, NAME(c->level[j].name), c->level[j].line);
      close(fd);
      free(name);
      return Fail(c, "%s%s '%s' includes itself (%s'%s'): an options file cannot include itself, directly or through other files", where, what, NAME(given), chain, NAME(given));
    }
  }
  if (c->depth == MAX_DEPTH) {
    const char *chain = "";
    for (int j = 0; j < c->depth; j++) chain = Format("%s'%s' -> ", chain, NAME(c->level[j].name));
    close(fd);
    free(name);
    return Fail(c, "%s%s '%s': options files nested more than %d deep (%s'%s'): at most %d levels of -options_file", where, what, NAME(given), MAX_DEPTH, chain, NAME(given), MAX_DEPTH);
  }
  if (!(fp = fdopen(fd, "r"))) {
    int e = errno;
    close(fd);
    free(name);
    return Fail(c, "%scannot read %s '%s'%s: %s", where, what, NAME(given), note, strerror(e));
  }
  c->level[c->depth].dev  = st.st_dev;
  c->level[c->depth].ino  = st.st_ino;
  c->level[c->depth].name = given;
  c->level[c->depth].note = note[0] ? note : (!c->depth && !strncmp(where, "PETSC_OPTIONS", 13)) ? " (named in PETSC_OPTIONS)"
                                                                                                 : "";
  c->level[c->depth].line = 0;
  c->depth++;
  err = CheckLines(c, fp, what);
  c->depth--;
  fclose(fp);
  free(name);
  return err;
}

/* ---- the sources -------------------------------------------------------------------------- */

/* PetscOptionsProcessPrecedentFlags(): the last -skip_petscrc of the command line, with the next
   argument as its value unless that starts with '-' */
static int SkipPetscrc(int argc, char **argv)
{
  int skip = 0;

  for (int i = 1; i < argc; i++) {
    const char *v;
    if (!ValidKey(argv[i]) || !Is(argv[i], "-skip_petscrc")) continue;
    v = (i + 1 < argc && argv[i + 1][0] && argv[i + 1][0] != '-') ? argv[i + 1] : NULL;
    if (!v || Is(v, "true") || Is(v, "yes") || Is(v, "1") || Is(v, "on")) skip = 1;
    else skip = 0; /* false, or a value that PETSc refuses itself */
  }
  return skip;
}

/* PetscOptionsInsertString() on PETSC_OPTIONS */
static int CheckEnvironment(Checker *c)
{
  const char *env = getenv("PETSC_OPTIONS"), *where = "PETSC_OPTIONS: ";
  char       *copy, *cur, *first, *second;
  int         q, q2, err = 0;

  if (!env || !env[0]) return 0;
  for (const char *p = env; *p; p++)
    if ((unsigned char)*p < 0x20 || *p == 0x7f) return Fail(c, "%scontains the control character 0x%02x (a tab, a newline?): separate the options with blanks", where, (unsigned char)*p);
  if (!(copy = strdup(env))) return Fail(c, "%sout of memory", where);
  cur   = copy;
  first = NextToken(&cur, ' ', &q);
  while (first && !err) {
    const char *file = NULL;
    int         yaml;

    if (!ValidKey(first)) {
      if (first[0]) err = Fail(c, "%s'%s' is neither an option nor the value of one: PETSC_OPTIONS is '-name [value] -name [value] ...' (quote a value with blanks)", where, TEXT(first));
      first = NextToken(&cur, ' ', &q);
    } else if (Is(first, "-options_file") || Is(first, "-options_file_yaml") || Is(first, "-options_string_yaml") || Is(first, "-prefix_push")) {
      second = NextToken(&cur, ' ', &q2);
      if (second && ValidKey(second) && !Is(first, "-options_string_yaml")) second = NULL; /* PETSc would take it as the file name */
      err = Act(c, where, first, second, &file, &yaml);
      if (!err && file) err = CheckFile(c, where, yaml ? "-options_file_yaml" : "-options_file", file, yaml, 1, "");
      first = NextToken(&cur, ' ', &q);
    } else if (Is(first, "-prefix_pop")) {
      err   = Act(c, where, first, NULL, &file, &yaml);
      first = NextToken(&cur, ' ', &q);
    } else {
      second = NextToken(&cur, ' ', &q2);
      if (strchr(first, '=')) err = FailEquals(c, where, TEXT(first), first, second, NULL);
      else if (second && !q2 && second[0] == '=') {
        char *save = cur;
        int   q3;
        err = FailEquals(c, where, Format("%s %s", TEXT(first), TEXT(second)), first, second, second[1] ? NULL : NextToken(&save, ' ', &q3));
      } else if (second && !ValidKey(second)) first = NextToken(&cur, ' ', &q);
      else first = second;
    }
  }
  free(copy);
  return err;
}

/* a word that could be the name of a scene (letters, digits, '_', '-', '.'; a letter first) */
static int IsName(const char *s)
{
  if (!isalpha((unsigned char)s[0]) || strlen(s) > 64) return 0;
  for (; *s; s++)
    if (!isalnum((unsigned char)*s) && *s != '_' && *s != '-' && *s != '.') return 0;
  return 1;
}

/* PetscOptionsInsertArgs() on the command line */
static int CheckArguments(Checker *c, int argc, char **argv)
{
  const char *lastkey = NULL, *lastvalue = NULL; /* the last option given a value */

  for (int i = 1; i < argc;) {
    const char *a = argv[i], *file = NULL;
    int         yaml;

    if (!ValidKey(a)) {
      struct stat st;
      if (!a[0]) { /* an empty word: nothing */
        i++;
        continue;
      }
      return Fail(c, "'%s' on the command line is neither an option nor the value of one%s: options are '-name [value]'%s", TEXT(a),
                  lastkey && i >= 2 && argv[i - 1] == lastvalue ? Format(" (the value of %s is '%s')", TEXT(lastkey), TEXT(lastvalue)) : "",
                  !stat(a, &st) && S_ISREG(st.st_mode) ? Format("; to read options from the file: -options_file %s", NAME(a))
                  : IsName(a)                          ? Format("; picgas takes no arguments: a scene is chosen with -pic_scene (-pic_scene %s), -help lists the options", a)
                                                       : "; quote a value with blanks");
    }
    if (Is(a, "-options_file") || Is(a, "-options_file_yaml") || Is(a, "-options_string_yaml") || Is(a, "-prefix_push")) {
      const char *v = (i + 1 < argc && argv[i + 1][0] != '-') ? argv[i + 1] : NULL;
      if (Act(c, "", a, v, &file, &yaml)) return 1;
      if (file && CheckFile(c, "", yaml ? "-options_file_yaml" : "-options_file", file, yaml, 1, "")) return 1;
      i += 2;
    } else if (Is(a, "-prefix_pop")) {
      if (Act(c, "", a, NULL, &file, &yaml)) return 1;
      i++;
    } else {
      const char *v = (i + 1 < argc && !ValidKey(argv[i + 1])) ? argv[i + 1] : NULL;
      if (strchr(a, '=') || (v && !strcmp(v, "="))) {
        const char *next = strchr(a, '=') ? v : (i + 2 < argc ? argv[i + 2] : NULL);
        return FailEquals(c, "command line: ", strchr(a, '=') ? TEXT(a) : Format("%s =%s%s", TEXT(a), next ? " " : "", next ? TEXT(next) : ""), a, strchr(a, '=') ? v : NULL, next);
      }
      lastkey   = v ? a : NULL;
      lastvalue = v;
      i += v ? 2 : 1;
    }
  }
  return 0;
}

int CLICheckOptionSources(int argc, char **argv, char *msg, size_t len)
{
  Checker     c;
  const char *note = " (read at start-up unless -skip_petscrc is given)";
  int         err  = 0;

  memset(&c, 0, sizeof(c));
  c.msg = msg;
  c.len = len;
  if (len) msg[0] = 0;
  /* in PetscOptionsInsert()'s order: the prefix stack goes on from one source to the next */
  if (!SkipPetscrc(argc, argv)) {
    const char *home = getenv("HOME");
    if (home && home[0]) { /* PetscGetHomeDirectory() */
      char *rc = (char *)malloc(strlen(home) + sizeof("/.petscrc"));
      if (!rc) err = Fail(&c, "out of memory");
      else {
        sprintf(rc, "%s/.petscrc", home);
        err = CheckFile(&c, "", NULL, rc, 0, 0, note);
        free(rc);
      }
    }
    if (!err) err = CheckFile(&c, "", NULL, ".petscrc", 0, 0, note);
    if (!err) err = CheckFile(&c, "", NULL, "petscrc", 0, 0, note);
  }
  if (!err) err = CheckEnvironment(&c);
  if (!err) err = CheckArguments(&c, argc, argv);
  FreeKept();
  return err;
}
