/* This file is part of volbake; see vb.h for version/license details */
/* A nesting-depth pre-scan for every JSON text volbake parses (glTF and the GLB JSON chunk,
 * manifest lines, .raw sidecars), run before any recursive parser sees the text: tinygltf's
 * JSON -> Value conversion recurses once per level, so 20,000 nested arrays in a 41 KB file
 * overflow the stack (issue 10).  The scan is linear, iterative and needs no memory; it
 * checks depth only (the real parser reports every other syntax error). */
#include "../vb.h"

vb_result vb_json_check_depth(const char* text, size_t len, const char* name, vb_error* err)
{
    unsigned depth = 0;
    int in_string = 0;
    for (size_t i = 0; i < len; ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i; /* the escaped character cannot end the string */
            else if (c == '"')
                in_string = 0;
        } else if (c == '"') {
            in_string = 1;
        } else if (c == '[' || c == '{') {
            if (++depth > VB_JSON_MAX_DEPTH)
                return vb_error_set(err, VB_E_INPUT,
                                    "%s: JSON nested deeper than %d levels (at byte %zu): refused before parsing",
                                    name, VB_JSON_MAX_DEPTH, i);
        } else if ((c == ']' || c == '}') && depth > 0) {
            --depth;
        }
    }
    return VB_OK;
}
