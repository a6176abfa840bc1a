/* This file is part of volbake; see vb.h for version/license details */
/* Batch manifest lines (cli/manifest.c, issue 11): quoting and escapes, comments and blank
 * lines, JSON lines, the 128-word and 64 KiB limits, errors naming PATH:LINE; and the one
 * JSON reader (io/json_read.c) under it. */
#define _POSIX_C_SOURCE 200809L
#include "unit.h"

#include "cli/manifest.h"
#include "io/json_read.h"

/* Writes text to a scratch manifest; its path. */
static const char* manifest_file(const char* name, const char* text, size_t len)
{
    static char path[600];
    snprintf(path, sizeof(path), "%s/%s", unit_tmpdir(), name);
    FILE* f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, len, f), len);
    fclose(f);
    return path;
}

static void test_split_words(void** state)
{
    (void)state;
    char* w[8];
    char s1[] = "  a.gltf  \"my grid.vdb\" -o 'it''s' x\\ y \"q\\\"t\" 's\\'";
    assert_int_equal(cli_manifest_split_words(s1, w, 8), 7);
    assert_string_equal(w[0], "a.gltf");
    assert_string_equal(w[1], "my grid.vdb");
    assert_string_equal(w[2], "-o");
    assert_string_equal(w[3], "its"); /* adjacent quoted parts join */
    assert_string_equal(w[4], "x y");
    assert_string_equal(w[5], "q\"t");
    assert_string_equal(w[6], "s\\");
    char s2[] = "a 's\\' b"; /* no escapes inside single quotes */
    assert_int_equal(cli_manifest_split_words(s2, w, 8), 3);
    assert_string_equal(w[1], "s\\");
    char s3[] = "a \"open";
    assert_int_equal(cli_manifest_split_words(s3, w, 8), -1);
    char s4[] = "1 2 3";
    assert_int_equal(cli_manifest_split_words(s4, w, 3), 3);
    char s5[] = "1 2 3 4";
    assert_int_equal(cli_manifest_split_words(s5, w, 3), -2);
    char s6[] = "   ";
    assert_int_equal(cli_manifest_split_words(s6, w, 3), 0);
}

static int json_words(const char* line, char** w, int max, char* why)
{
    static cli_strings p;
    return cli_manifest_json_words(line, &p, w, max, why, 128);
}

static void test_json_lines(void** state)
{
    (void)state;
    char* w[16];
    char why[128];
    int n = json_words(
        "{\"mesh\": \"a b.gltf\", \"grid\": \"g.vdb\", \"output\": \"o.ktx2\", \"force\": true, "
        "\"options\": \"--pad 2 -f 'rgba16f'\"}",
        w, 16, why);
    assert_int_equal(n, 9);
    const char* want[] = {"a b.gltf", "g.vdb", "-o", "o.ktx2", "--force", "--pad", "2", "-f", "rgba16f"};
    for (int i = 0; i < 9; ++i)
        assert_string_equal(w[i], want[i]);
    /* mesh null or absent: --no-mesh last; options as an array; depfile; escapes */
    n = json_words(
        "{\"mesh\": null, \"grid\": \"g\\u00e9\\/\\\"x\\\".vdb\", \"options\": [\"--pad\", \"1\"], "
        "\"depfile\": \"d.d\", \"force\": false}",
        w, 16, why);
    assert_int_equal(n, 6);
    assert_string_equal(w[0], "g\xc3\xa9/\"x\".vdb");
    assert_string_equal(w[1], "--pad");
    assert_string_equal(w[3], "--depfile");
    assert_string_equal(w[5], "--no-mesh");
    assert_int_equal(json_words("{}", w, 16, why), 1);
    assert_int_equal(json_words("{\"options\": []}", w, 16, why), 1);
    /* errors say what is wrong */
    assert_int_equal(json_words("{\"colour\": \"red\"}", w, 16, why), -1);
    assert_non_null(strstr(why, "unknown key"));
    assert_int_equal(json_words("{\"output\": 5}", w, 16, why), -1);
    assert_string_equal(why, "key \"output\" must be a string");
    assert_int_equal(json_words("{\"force\": \"yes\"}", w, 16, why), -1);
    assert_string_equal(why, "key \"force\" must be true or false");
    assert_int_equal(json_words("{\"force\": truex}", w, 16, why), -1);
    assert_int_equal(json_words("{\"grid\": \"a\", \"grid\": \"b\"}", w, 16, why), -1);
    assert_string_equal(why, "key \"grid\" is given twice");
    assert_int_equal(json_words("{\"grid\": \"a\" \"output\": \"b\"}", w, 16, why), -1);
    assert_non_null(strstr(why, "expected , or }"));
    assert_int_equal(json_words("{\"grid\": \"a\"} x", w, 16, why), -1);
    assert_string_equal(why, "text after the JSON object");
    assert_int_equal(json_words("{grid: \"a\"}", w, 16, why), -1);
    assert_non_null(strstr(why, "a key must be a \"string\""));
    assert_int_equal(json_words("{\"grid\": \"a\\q\"}", w, 16, why), -1);     /* not a JSON escape */
    assert_int_equal(json_words("{\"grid\": \"a\\u0000\"}", w, 16, why), -1); /* no NUL in a path */
    assert_int_equal(json_words("{\"grid\": \"a\\ud800\"}", w, 16, why), -1); /* a lone surrogate */
    assert_int_equal(json_words("{\"options\": [\"a\", 1]}", w, 16, why), -1);
    assert_int_equal(json_words("{\"options\": \"a 'b\"}", w, 16, why), -1);
    /* the word limit counts the added words too */
    assert_int_equal(json_words("{\"grid\": \"g\", \"options\": [\"1\", \"2\"]}", w, 3, why), -1);
    assert_int_equal(json_words("{\"grid\": \"g\", \"options\": [\"1\", \"2\"]}", w, 4, why), 4);
    /* nesting past the limit is refused before parsing */
    char deep[400] = "{\"options\": ";
    for (int i = 0; i < VB_JSON_MAX_DEPTH + 1; ++i)
        strcat(deep, "[");
    assert_int_equal(json_words(deep, w, 16, why), -1);
    assert_non_null(strstr(why, "nested deeper than 64 levels"));
}

/* Runs a manifest to its end or first failure; the number of jobs read.  The last job's
 * words (m->argv) live in g_pool until the next call. */
static cli_strings g_pool;
static int read_all(const char* path, cli_manifest* m, int* last)
{
    cli_strings_free(&g_pool);
    memset(&g_pool, 0, sizeof(g_pool));
    int jobs = 0;
    *last = cli_manifest_open(m, path, &g_pool);
    while (*last == CLI_MANIFEST_JOB && (*last = cli_manifest_next(m, &g_pool)) == CLI_MANIFEST_JOB)
        ++jobs;
    cli_manifest_close(m);
    return jobs;
}

static void test_manifest_file(void** state)
{
    (void)state;
    static cli_manifest m;
    int last;
    const char text[] =
        "# a comment\n\n   \t\n  # indented comment\na.gltf g.vdb -o o.ktx2\n"
        "{\"grid\": \"g.vdb\", \"output\": \"p.ktx2\"}\r\nlast.gltf g.vdb -o q.ktx2";
    const char* path = manifest_file("m.txt", text, sizeof(text) - 1);
    cli_strings p = {0};
    assert_int_equal(cli_manifest_open(&m, path, &p), CLI_MANIFEST_JOB);
    assert_int_equal(m.regular, 1);
    assert_string_equal(m.dir, unit_tmpdir()); /* relative paths resolve against it */
    assert_int_equal(cli_manifest_next(&m, &p), CLI_MANIFEST_JOB);
    assert_int_equal(m.argc, 5);
    assert_string_equal(m.argv[0], "bake");
    assert_string_equal(m.argv[4], "o.ktx2");
    assert_null(m.argv[5]);
    char where[700];
    snprintf(where, sizeof(where), "%s:5", path);
    assert_string_equal(m.where, where);
    assert_int_equal(cli_manifest_next(&m, &p), CLI_MANIFEST_JOB); /* a CR before the newline is space */
    assert_string_equal(m.argv[2], "-o");
    assert_string_equal(m.argv[m.argc - 1], "--no-mesh");
    assert_int_equal(cli_manifest_next(&m, &p), CLI_MANIFEST_JOB); /* no newline at the end */
    assert_string_equal(m.argv[1], "last.gltf");
    assert_int_equal(cli_manifest_next(&m, &p), CLI_MANIFEST_END);
    cli_manifest_close(&m);
    cli_strings_free(&p);

    /* errors name PATH:LINE and what is wrong (exit 2) */
    path = manifest_file("bad.txt", "a g -o o\n\n# c\na g -o \"open\n", 24);
    assert_int_equal(read_all(path, &m, &last), 1);
    assert_int_equal(last, CLI_MANIFEST_FAIL);
    assert_int_equal(m.exit_code, 2);
    snprintf(where, sizeof(where), "%s:4: unterminated quote", path);
    assert_string_equal(m.error, where);
    path = manifest_file("nul.txt", "a g -o o\nb\0c\n", 13);
    assert_int_equal(read_all(path, &m, &last), 1);
    snprintf(where, sizeof(where), "%s:2: line holds a NUL byte", path);
    assert_string_equal(m.error, where);
    path = manifest_file("json.txt", "\n{\"grid\": 1}\n", 13);
    assert_int_equal(read_all(path, &m, &last), 0);
    snprintf(where, sizeof(where), "%s:2: key \"grid\" must be a string", path);
    assert_string_equal(m.error, where);

    /* 128 words pass, 129 do not */
    char line[2048] = "";
    for (int i = 0; i < CLI_MANIFEST_MAX_WORDS; ++i)
        strcat(line, "w ");
    strcat(line, "\n");
    path = manifest_file("w128.txt", line, strlen(line));
    assert_int_equal(read_all(path, &m, &last), 1);
    assert_int_equal(last, CLI_MANIFEST_END);
    strcpy(line + strlen(line) - 1, "x\n");
    path = manifest_file("w129.txt", line, strlen(line));
    assert_int_equal(read_all(path, &m, &last), 0);
    assert_int_equal(m.exit_code, 2);
    snprintf(where, sizeof(where), "%s:1: more than 128 words", path);
    assert_string_equal(m.error, where);
    /* 65536 bytes pass, 65537 do not */
    char* big = malloc(CLI_MANIFEST_MAX_LINE + 3);
    assert_non_null(big);
    memset(big, 'x', CLI_MANIFEST_MAX_LINE + 2);
    big[CLI_MANIFEST_MAX_LINE] = '\n';
    path = manifest_file("l65536.txt", big, CLI_MANIFEST_MAX_LINE + 1);
    assert_int_equal(read_all(path, &m, &last), 1);
    assert_int_equal(strlen(m.argv[1]), CLI_MANIFEST_MAX_LINE);
    big[CLI_MANIFEST_MAX_LINE] = 'x';
    big[CLI_MANIFEST_MAX_LINE + 1] = '\n';
    path = manifest_file("l65537.txt", big, CLI_MANIFEST_MAX_LINE + 2);
    assert_int_equal(read_all(path, &m, &last), 0);
    snprintf(where, sizeof(where), "%s:1: line longer than 65536 bytes", path);
    assert_string_equal(m.error, where);
    free(big);

    /* a folder is not a manifest; a missing one cannot be opened (exit 4) */
    assert_int_equal(read_all(unit_tmpdir(), &m, &last), 0);
    assert_int_equal(m.exit_code, 4);
    assert_non_null(strstr(m.error, "not a regular file"));
    snprintf(line, sizeof(line), "%s/missing.txt", unit_tmpdir());
    assert_int_equal(read_all(line, &m, &last), 0);
    assert_int_equal(m.exit_code, 4);
    assert_non_null(strstr(m.error, "cannot open"));
}

static void test_json_reader(void** state)
{
    (void)state;
    vb_json_reader r;
    const char text[] = " { \"a\" : [1, 2.5e1, -3] , \"b\": {\"x\": [true, false, null, \"s\"]}, \"c\": 1e999 } ";
    vb__json_init(&r, text, sizeof(text) - 1);
    char key[4];
    double v[3];
    assert_true(vb__json_eat(&r, '{'));
    assert_true(vb__json_string(&r, key, sizeof(key), NULL) && vb__json_eat(&r, ':'));
    assert_string_equal(key, "a");
    assert_true(vb__json_numbers(&r, v, 3));
    assert_near(v[1], 25.0, 0);
    assert_true(vb__json_eat(&r, ','));
    assert_true(vb__json_string(&r, key, sizeof(key), NULL) && vb__json_eat(&r, ':'));
    assert_true(vb__json_skip(&r));
    assert_true(vb__json_eat(&r, ','));
    assert_true(vb__json_string(&r, key, sizeof(key), NULL) && vb__json_eat(&r, ':'));
    vb_json_reader probe = r;
    assert_false(vb__json_number(&probe, v)); /* out of double's range */
    assert_true(vb__json_skip(&r));           /* but still a value to skip */
    assert_true(vb__json_eat(&r, '}'));
    assert_int_equal(vb__json_peek(&r), -1);
    /* truncation keeps the full length; the byte range is the end (no NUL needed) */
    const char s[] = "\"abcdef\"xyz";
    size_t len = 0;
    vb__json_init(&r, s, 8);
    assert_true(vb__json_string(&r, key, sizeof(key), &len));
    assert_string_equal(key, "abc");
    assert_int_equal(len, 6);
    vb__json_init(&r, s, 7); /* the closing quote outside the range */
    assert_false(vb__json_string(&r, key, sizeof(key), NULL));
    /* skipping is bounded like vb_json_check_depth: 64 levels pass, 65 are refused */
    char deep[200];
    memset(deep, '[', 65);
    memset(deep + 65, ']', 65);
    vb__json_init(&r, deep, 130);
    assert_false(vb__json_skip(&r));
    vb__json_init(&r, deep + 1, 128);
    assert_true(vb__json_skip(&r));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_words),
        cmocka_unit_test(test_json_lines),
        cmocka_unit_test(test_manifest_file),
        cmocka_unit_test(test_json_reader),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
