/* This file is part of volbake; see vb.h for version/license details */
/* Parsers of untrusted bytes (issue 10): the JSON depth pre-scan, regular-file opens that
 * never block, OBJ numbers tinyobjloader would read as 0. */
#define _POSIX_C_SOURCE 200809L
#include "unit.h"

#include <sys/stat.h>
#include <unistd.h>

static vb_result depth_of(int depth, const char* open, const char* close)
{
    char buf[4096];
    size_t n = 0;
    for (int i = 0; i < depth; ++i)
        n += (size_t)snprintf(buf + n, sizeof(buf) - n, "%s", open);
    for (int i = 0; i < depth; ++i)
        n += (size_t)snprintf(buf + n, sizeof(buf) - n, "%s", close);
    vb_error err = {0};
    return vb_json_check_depth(buf, n, "t.json", &err);
}

static void test_json_depth(void** state)
{
    (void)state;
    assert_int_equal(depth_of(VB_JSON_MAX_DEPTH, "[", "]"), VB_OK);
    assert_int_equal(depth_of(VB_JSON_MAX_DEPTH + 1, "[", "]"), VB_E_INPUT);
    assert_int_equal(depth_of(VB_JSON_MAX_DEPTH, "{\"a\":", "}"), VB_OK);
    assert_int_equal(depth_of(VB_JSON_MAX_DEPTH + 1, "{\"a\":", "}"), VB_E_INPUT);
    /* brackets inside strings (also after an escaped quote) do not count; closing ones
     * without an opening one do not go below zero */
    char s[1024];
    size_t n = (size_t)snprintf(s, sizeof(s), "{\"k\\\"[[\":\"");
    for (int i = 0; i < 200; ++i)
        s[n++] = '[';
    n += (size_t)snprintf(s + n, sizeof(s) - n, "\"]]]]]]}");
    vb_error err = {0};
    assert_int_equal(vb_json_check_depth(s, n, "s.json", &err), VB_OK);
    /* the message names the file and the limit */
    memset(&err, 0, sizeof(err));
    char deep[200];
    memset(deep, '[', sizeof(deep));
    assert_int_equal(vb_json_check_depth(deep, sizeof(deep), "d.gltf", &err), VB_E_INPUT);
    assert_non_null(strstr(err.msg, "d.gltf: JSON nested deeper than 64 levels"));
}

static void test_fifo_never_blocks(void** state)
{
    (void)state;
    char path[600];
    snprintf(path, sizeof(path), "%s/vb_unit_fifo_%d", unit_tmpdir(), (int)getpid());
    unlink(path);
    assert_int_equal(mkfifo(path, 0600), 0);
    vb_error err = {0};
    FILE* f = (FILE*)1;
    assert_int_equal(vb_file_open_regular(path, &f, &err), VB_E_IO); /* returns: no writer needed */
    assert_null(f);
    assert_non_null(strstr(err.msg, "not a regular file"));
    uint8_t* data = NULL;
    size_t size = 0;
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_file_read_all(path, 0, &data, &size, &err), VB_E_IO);
    assert_null(data);
    memset(&err, 0, sizeof(err));
    assert_int_equal(vb_file_check_regular(path, &err), VB_E_IO);
    unlink(path);
}

static void test_obj_numbers(void** state)
{
    (void)state;
    static const char* const bad[] = {"v nan 0 0\n", "v 0 -inf 0\n",  "vt 0 NaN\n",
                                      "vn 0 0 1x\n", "v 1e999 0 0\n", "v 0x1p3 0 0\n"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); ++i) {
        char text[256];
        int n = snprintf(text, sizeof(text), "v 0 0 0\nv 1 0 0\nv 0 1 0\n%sf 1 2 3\n", bad[i]);
        vb_mesh* m = (vb_mesh*)1;
        vb_error err = {0};
        assert_int_equal(vb_obj_read_memory(text, (size_t)n, "n.obj", NULL, &m, NULL, &err), VB_E_INPUT);
        assert_null(m);
        assert_non_null(strstr(err.msg, "n.obj: line 4: "));
    }
    const char ok[] = "v -1.5e+0 +2 .5 # comment\nv 1 0 0\n  v\t0 1 0\nvp 0.5\nf 1 2 3\n";
    vb_mesh* m = NULL;
    vb_error err = {0};
    assert_int_equal(vb_obj_read_memory(ok, sizeof(ok) - 1, "ok.obj", NULL, &m, NULL, &err), VB_OK);
    assert_int_equal(m->vertex_count, 3);
    assert_near(m->positions[0], -1.5, 0.0);
    vb_mesh_free(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_json_depth),
        cmocka_unit_test(test_fifo_never_blocks),
        cmocka_unit_test(test_obj_numbers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
