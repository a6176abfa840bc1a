/* This file is part of volbake; see vb.h for version/license details */
/* The settings table (issue 11, src/core/settings.c): enum names round-trip, defaults,
 * range errors name the option (SPEC §6 exit 2), the options text, inputs-hash fields and
 * metadata keys of a bake, and the reader of files written before the per-setting keys. */
#include "unit.h"

#include "core/settings.h"

/* every enum value: name -> value -> name; every alias to a canonical value */
static void test_enum_round_trip(void** state)
{
    (void)state;
    int enums = 0;
    for (int id = 0; id < VB_SET_COUNT; ++id) {
        const vb_setting* s = vb_setting_get((vb_setting_id)id);
        assert_non_null(s);
        assert_int_equal(s->id, id); /* the table is indexed by id */
        assert_non_null(s->option);
        if (s->kind != VB_SETTING_ENUM)
            continue;
        ++enums;
        size_t n = s->names ? s->name_count : (size_t)VB_FORMAT_COUNT;
        for (size_t i = 0; i < n; ++i) {
            const char* name = s->names ? s->names[i].name : vb_format_get((vb_format)i)->name;
            vb_setting_value v;
            char msg[256];
            assert_true(vb_setting_parse(s, name, &v, msg, sizeof(msg)));
            const char* back = vb_setting_name_of(s, v.i);
            assert_non_null(back);
            vb_setting_value again;
            assert_true(vb_setting_parse(s, back, &again, NULL, 0));
            assert_int_equal(again.i, v.i); /* canonical name -> the same value */
            char text[32];
            vb_setting_format(s, v, text, sizeof(text));
            assert_string_equal(text, back);
        }
    }
    assert_true(enums >= 7);
    /* aliases and the zero default */
    vb_setting_value v;
    assert_true(vb_setting_parse(vb_setting_get(VB_SET_FILL), "neighbours", &v, NULL, 0));
    assert_int_equal(v.i, VB_FILL_NEIGHBORS);
    assert_string_equal(vb_setting_name_of(vb_setting_get(VB_SET_FILL), v.i), "neighbors");
    assert_string_equal(vb_setting_name_of(vb_setting_get(VB_SET_SEAM_ORDER), 0), "lsq");
    assert_int_equal(vb_setting_canonical(vb_setting_get(VB_SET_SEAM_ORDER), 0), VB_SEAM_LSQ);
    assert_string_equal(vb_setting_name_of(vb_setting_get(VB_SET_FORMAT), VB_FORMAT_RGBA16F), "rgba16f");
}

static void test_defaults(void** state)
{
    (void)state;
    assert_int_equal(vb_setting_get(VB_SET_FORMAT)->def.i, VB_FORMAT_RGBA8);
    assert_int_equal(vb_setting_get(VB_SET_TANGENT)->def.i, VB_TANGENT_DPDU);
    assert_int_equal(vb_setting_get(VB_SET_SEAM_ORDER)->def.i, VB_SEAM_LSQ);
    assert_int_equal(vb_setting_get(VB_SET_UV_ORIGIN)->def.i, VB_UV_TOP_LEFT);
    assert_int_equal(vb_setting_get(VB_SET_ORTHOGONALIZE)->def.i, VB_ORTHO_AUTO);
    assert_int_equal(vb_setting_get(VB_SET_PAD)->def.i, 0);
    assert_int_equal(vb_setting_get(VB_SET_MAX_TEXELS)->def.i, 1 << 28);
    assert_int_equal(vb_setting_get(VB_SET_SAMPLES)->def.i, 100000);
    assert_near(vb_setting_get(VB_SET_UV_WELD)->def.d, 0.5, 0.0);
    assert_near(vb_setting_get(VB_SET_ENCODE_BAND)->def.d, 3.0, 0.0);
    assert_near(vb_setting_get(VB_SET_SYNTH_BAND)->def.d, 4.0, 0.0);
    /* a zeroed job reads as the defaults */
    vb_bake_job job;
    memset(&job, 0, sizeof(job));
    job.mesh_path = "m.gltf";
    size_t n;
    const vb_setting_use* uses = vb_settings_of("bake", &n);
    assert_true(n >= 10);
    for (size_t i = 0; i < n; ++i) {
        const vb_setting* s = vb_setting_get(uses[i].id);
        vb_setting_value v = vb_setting_load(&uses[i], &job);
        if (s->kind == VB_SETTING_ENUM)
            assert_int_equal(vb_setting_canonical(s, v.i), s->def.i);
    }
    /* every command's settings have a help line */
    const char* cmds[4] = {"bake", "encode", "eval", "synth"};
    for (int c = 0; c < 4; ++c) {
        uses = vb_settings_of(cmds[c], &n);
        assert_true(n > 0);
        for (size_t i = 0; i < n; ++i)
            assert_non_null(strstr(uses[i].help, vb_setting_get(uses[i].id)->option));
    }
}

static void expect_error(vb_setting_id id, const char* value, const char* message)
{
    vb_setting_value v;
    char msg[256];
    assert_false(vb_setting_parse(vb_setting_get(id), value, &v, msg, sizeof(msg)));
    assert_string_equal(msg, message);
}

/* the usage errors of SPEC §6 (exit 2), as the commands printed them before the table */
static void test_range_errors(void** state)
{
    (void)state;
    expect_error(VB_SET_PAD, "65", "--pad takes a whole number from 0 to 64 (got '65')");
    expect_error(VB_SET_PAD, "-1", "--pad takes a whole number from 0 to 64 (got '-1')");
    expect_error(VB_SET_PAD, "1x", "--pad takes a whole number from 0 to 64 (got '1x')");
    expect_error(VB_SET_SEAM_ORDER, "3", "--seam-order takes 1, 2 or lsq (got '3')");
    expect_error(VB_SET_FILL, "x", "--fill takes neighbors or none (got 'x')");
    expect_error(VB_SET_TANGENT, "dPdu", "--tangent takes dpdu or gradu (got 'dPdu')");
    expect_error(VB_SET_UV_ORIGIN, "top", "--uv-origin takes top-left or bottom-left (got 'top')");
    expect_error(VB_SET_FORMAT, "rgba9", "unknown --format 'rgba9' (rgba8, rgb10a2, rgba16f, rgba32f, rgba8u)");
    expect_error(VB_SET_ZSTD, "23", "--zstd takes a level from 1 to 22 (got '23')");
    expect_error(VB_SET_MAX_TEXELS, "0", "--max-texels takes a positive whole number (got '0')");
    expect_error(VB_SET_UV_WELD, "64.5", "--uv-weld takes 0..64 texels (got '64.5')");
    expect_error(VB_SET_UV_WELD, "nan", "--uv-weld takes 0..64 texels (got 'nan')");
    expect_error(VB_SET_ENCODE_RESOLUTION, "3", "--resolution takes 4..8192 (got '3')");
    expect_error(VB_SET_SYNTH_RESOLUTION, "4097", "--resolution takes 4..4096 (got '4097')");
    expect_error(VB_SET_MAX_MEAN, "181", "--max-mean takes degrees from 0 to 180 (got '181')");
    expect_error(VB_SET_SAMPLES, "0", "--samples takes a whole number from 1 to 10000000 or 'vertices' (got '0')");
    expect_error(VB_SET_REF, "x", "--ref takes tangents or uv (got 'x')");
    expect_error(VB_SET_UV_RULE, "x", "--uv-rule takes closest or plane (got 'x')");
    vb_setting_value v;
    assert_true(vb_setting_parse(vb_setting_get(VB_SET_PAD), "64", &v, NULL, 0));
    assert_int_equal(v.i, 64);
    assert_true(vb_setting_parse(vb_setting_get(VB_SET_SKEW), "-4", &v, NULL, 0));
    assert_near(v.d, -4.0, 0.0);
}

/* the options text, hash fields and keys of a bake are the ones written before the table */
static void test_bake_text_hash_keys(void** state)
{
    (void)state;
    vb_bake_job job;
    memset(&job, 0, sizeof(job));
    job.mesh_path = "m.gltf";
    job.output_path = "o.ktx2";
    char text[512], hash[512];
    vb_bake_options_text(&job, VB_IN_KTX2, text, sizeof(text));
    assert_string_equal(text,
                        "--format rgba8 --tangent dpdu --seam-order lsq --fill neighbors --orthogonalize auto "
                        "--uv-origin top-left --pad 0");
    vb_bake_hash_fields(&job, VB_IN_KTX2, hash, sizeof(hash));
    assert_string_equal(hash,
                        " format=0 tangent=0 seam=3 fill=0 ortho=0 origin=0 pad=0 all=0 zstd=0 bitangent=0 "
                        "mesh=1");
    job.mesh_path = NULL;
    job.format = VB_FORMAT_RGBA16F;
    job.bake.tangent = VB_TANGENT_GRADU;
    job.bake.seam_order = 2;
    job.bake.fill = VB_FILL_NONE;
    job.bake.orthogonalize = VB_ORTHO_OFF;
    job.bake.uv_origin = VB_UV_BOTTOM_LEFT;
    job.active.pad = 3;
    job.active.all_primitives = 1;
    job.bitangent = 1;
    job.zstd_level = 5;
    vb_bake_options_text(&job, VB_IN_VDB, text, sizeof(text)); /* a .vdb has no packing */
    assert_string_equal(text,
                        "--tangent gradu --seam-order 2 --fill none --orthogonalize off --uv-origin bottom-left "
                        "--pad 3 --all-primitives --no-mesh");
    vb_bake_hash_fields(&job, VB_IN_VDB, hash, sizeof(hash));
    assert_string_equal(hash,
                        " format=0 tangent=1 seam=2 fill=1 ortho=2 origin=1 pad=3 all=1 zstd=0 bitangent=1 "
                        "mesh=0");
    vb_kv kv[VB_SET_COUNT];
    char values[VB_SET_COUNT][32];
    size_t n = vb_bake_metadata(&job, VB_IN_KTX2, kv, values);
    const char* want[][2] = {
        {"volbake.format", "rgba16f"}, {"volbake.tangent", "gradu"},     {"volbake.seamOrder", "2"},
        {"volbake.fill", "none"},      {"volbake.orthogonalize", "off"}, {"volbake.uvOrigin", "bottom-left"},
        {"volbake.pad", "3"},          {"volbake.allPrimitives", "on"},  {"volbake.zstd", "5"},
        {"volbake.noMesh", "on"}};
    assert_int_equal(n, sizeof(want) / sizeof(want[0]));
    for (size_t i = 0; i < n; ++i) {
        assert_string_equal(kv[i].key, want[i][0]);
        assert_string_equal(kv[i].value, want[i][1]);
        /* every key is the table's and its value parses back to the job's */
        const vb_setting* s = vb_setting_by_key(kv[i].key);
        assert_non_null(s);
        vb_setting_value v;
        assert_true(vb_setting_parse(s, kv[i].value, &v, NULL, 0));
    }
}

/* Files written before the per-setting keys hold only volbake.options: read word by word
 * (a value that only looks like an option inside another word is not one). */
static void test_legacy_options_text(void** state)
{
    (void)state;
    const char* old =
        "--format rgb10a2 --tangent gradu --seam-order 1 --fill none --orthogonalize on "
        "--uv-origin bottom-left --pad 12 --all-primitives";
    vb_setting_value v;
    assert_int_equal(vb_setting_from_options(old, VB_SET_UV_ORIGIN, &v), 1);
    assert_int_equal(v.i, VB_UV_BOTTOM_LEFT);
    assert_int_equal(vb_setting_from_options(old, VB_SET_TANGENT, &v), 1);
    assert_int_equal(v.i, VB_TANGENT_GRADU);
    assert_int_equal(vb_setting_from_options(old, VB_SET_FORMAT, &v), 1);
    assert_int_equal(v.i, VB_FORMAT_RGB10A2);
    assert_int_equal(vb_setting_from_options(old, VB_SET_PAD, &v), 1);
    assert_int_equal(v.i, 12);
    assert_int_equal(vb_setting_from_options(old, VB_SET_SEAM_ORDER, &v), 1);
    assert_int_equal(v.i, 1);
    assert_int_equal(vb_setting_from_options(old, VB_SET_ORTHOGONALIZE, &v), 1);
    assert_int_equal(v.i, VB_ORTHO_ON);
    assert_int_equal(vb_setting_from_options(old, VB_SET_ALL_PRIMITIVES, &v), 1);
    assert_int_equal(v.i, 1);
    assert_int_equal(vb_setting_from_options(old, VB_SET_NO_MESH, &v), 0); /* absent: the default */
    assert_int_equal(v.i, 0);
    /* a substring is not a word: "--uv-origin bottom-left" inside another option's value */
    assert_int_equal(vb_setting_from_options("--pad 0 --x--uv-origin bottom-left", VB_SET_UV_ORIGIN, &v), 0);
    assert_int_equal(v.i, VB_UV_TOP_LEFT);
    assert_int_equal(vb_setting_from_options("--uv-origin bottom-leftish", VB_SET_UV_ORIGIN, &v), 0);
    assert_int_equal(v.i, VB_UV_TOP_LEFT);
    assert_int_equal(vb_setting_from_options(NULL, VB_SET_TANGENT, &v), 0);
    assert_int_equal(vb_setting_from_options("--tangent", VB_SET_TANGENT, &v), 0);

    /* the readers' view (vb_texture_setting): the key first, else the options text */
    assert_int_equal(vb_texture_setting("volbake.uvOrigin=bottom-left\nvolbake.options=--uv-origin top-left\n",
                                        VB_SET_UV_ORIGIN, &v),
                     2);
    assert_int_equal(v.i, VB_UV_BOTTOM_LEFT);
    assert_int_equal(
        vb_texture_setting("volbake.options=--tangent dpdu --uv-origin bottom-left\n", VB_SET_UV_ORIGIN, &v), 1);
    assert_int_equal(v.i, VB_UV_BOTTOM_LEFT);
    assert_int_equal(vb_texture_setting("volbake.generator=x\n", VB_SET_UV_ORIGIN, &v), 0);
    assert_int_equal(v.i, VB_UV_TOP_LEFT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_enum_round_trip),     cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_range_errors),        cmocka_unit_test(test_bake_text_hash_keys),
        cmocka_unit_test(test_legacy_options_text),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
