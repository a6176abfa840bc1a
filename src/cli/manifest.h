/* This file is part of volbake; see vb.h for version/license details */
/* Batch manifests (issue 6; split out of cmd_bake_batch.c in issue 11): one job a line,
 * either bake's own arguments (MESH GRID -o OUT [OPTIONS], with "double" or 'single'
 * quotes and \ escapes) or a JSON object {"mesh", "grid", "output", "depfile", "force",
 * "options": "..." or [...]} (mesh null or absent: --no-mesh).  Blank lines and lines
 * starting with # are skipped.  No I/O besides the manifest itself and no printing: a
 * failure is a message in m->error for the caller to print, and an exit code. */
#ifndef VB_CLI_MANIFEST_H
#define VB_CLI_MANIFEST_H

#include <stddef.h>
#include <stdio.h>

/* Manifest limits (man page LIMITS; exit 2 naming the line): words a line may have,
 * bytes a line may have (a line is read into memory whole). */
#define CLI_MANIFEST_MAX_WORDS 128
#define CLI_MANIFEST_MAX_LINE 65536

/* Strings kept for the run (freed together). */
typedef struct cli_strings {
    char** s;
    size_t n, cap;
} cli_strings;
/* Keeps s (malloc'ed; NULL passes through); NULL, with s freed, when out of memory. */
char* cli_strings_keep(cli_strings* p, char* s);
/* A new kept text a + b + c; NULL when out of memory. */
char* cli_strings_cat(cli_strings* p, const char* a, const char* b, const char* c);
void cli_strings_free(cli_strings* p);

/* Splits a text line into words in place: whitespace separates, quotes group, \ escapes.
 * Returns the count, -1 for an unterminated quote, -2 for more than max words. */
int cli_manifest_split_words(char* s, char** word, int max);
/* A JSON line {"mesh": ..., "grid": ..., "output": ..., "depfile": ..., "force": true,
 * "options": ...} as bake's arguments (strings kept in p); the word count, or -1 with why
 * (why_size bytes) saying what is wrong (a key given twice, or a value of the wrong type,
 * is named: never "last wins"). */
int cli_manifest_json_words(const char* s, cli_strings* p, char** word, int max, char* why, size_t why_size);

typedef enum cli_manifest_next_result {
    CLI_MANIFEST_END = 0,  /* no more lines */
    CLI_MANIFEST_JOB = 1,  /* m->argc, m->argv hold the next job's arguments */
    CLI_MANIFEST_FAIL = -1 /* m->error says why (PATH:LINE: what), m->exit_code is 2, 4 or 5 */
} cli_manifest_next_result;

typedef struct cli_manifest {
    const char* path;
    FILE* f;
    int regular;     /* a regular file (relative paths resolve against its folder) */
    const char* dir; /* that folder, "" for a stream (kept in the strings) */
    char* line;      /* CLI_MANIFEST_MAX_LINE + 1 bytes */
    unsigned lineno;
    char where[1100]; /* "PATH:LINE" of the last job */
    char error[1400];
    int exit_code;
    int argc;
    char* argv[CLI_MANIFEST_MAX_WORDS + 2]; /* "bake", the words, NULL */
} cli_manifest;

/* Opens PATH ("-" is stdin; a path under /dev/ or /proc/ is a stream; any other path must be
 * a regular file, checked without blocking: a FIFO nobody writes must not hang the batch).
 * CLI_MANIFEST_JOB on success (then cli_manifest_close it), CLI_MANIFEST_FAIL otherwise. */
int cli_manifest_open(cli_manifest* m, const char* path, cli_strings* p);
/* The next job; strings it needs are kept in p. */
int cli_manifest_next(cli_manifest* m, cli_strings* p);
void cli_manifest_close(cli_manifest* m);

#endif
