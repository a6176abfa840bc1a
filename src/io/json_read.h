/* This file is part of volbake; see vb.h for version/license details */
/* The one JSON reader of volbake's own texts (issue 11): .raw sidecars (io_raw.c) and
 * manifest lines (cli/manifest.c).  A cursor over a byte range, no tree and no recursion
 * past VB_JSON_MAX_DEPTH (vb_json_check_depth is the pre-scan every JSON text gets; issue
 * 10).  glTF goes through tinygltf, whose nlohmann::json is only tinygltf's dependency.
 * Every call skips JSON whitespace first and returns 1 on success, 0 on a syntax error
 * (the cursor is then somewhere inside the bad value). */
#ifndef VB_JSON_READ_H
#define VB_JSON_READ_H

#include "../vb.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vb_json_reader {
    const char* p;
    const char* end;
} vb_json_reader;

void vb__json_init(vb_json_reader* r, const void* text, size_t len);
/* The next byte after whitespace (not consumed), or -1 at the end. */
int vb__json_peek(vb_json_reader* r);
/* Consumes c if it is the next byte after whitespace. */
int vb__json_eat(vb_json_reader* r, char c);
/* A string, decoded (\" \\ \/ \b \f \n \r \t \uXXXX as UTF-8, surrogate pairs joined; any
 * other escape, a lone surrogate or \u0000 is a syntax error), into buf truncated to cap - 1
 * bytes and NUL-terminated (buf may be NULL with cap 0: skipped); *len (may be NULL) gets
 * the full decoded length. */
int vb__json_string(vb_json_reader* r, char* buf, size_t cap, size_t* len);
/* The same into a new text (malloc: free() it); NULL on a syntax error or out of memory. */
char* vb__json_string_new(vb_json_reader* r);
/* A finite number (strtod's syntax, at most 63 bytes). */
int vb__json_number(vb_json_reader* r, double* v);
/* '[' exactly count numbers ']' */
int vb__json_numbers(vb_json_reader* r, double* v, int count);
/* The word (true, false, null) if it comes next, not followed by a letter or digit. */
int vb__json_literal(vb_json_reader* r, const char* word);
/* Any value, nested at most VB_JSON_MAX_DEPTH levels (a hostile text cannot exhaust the
 * stack). */
int vb__json_skip(vb_json_reader* r);

#ifdef __cplusplus
}
#endif
#endif
