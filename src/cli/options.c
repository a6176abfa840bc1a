/* This file is part of volbake; see vb.h for version/license details */
/* The commands' settings on the command line: getopt_long entries, parsing, storing and
 * --help lines, all from the settings table (src/core/settings.c, issue 11). */
#include "cli.h"

#include <string.h>

size_t cli_options_build(const char* command, const struct option* own, struct option* out, size_t cap)
{
    size_t n = 0, count;
    const vb_setting_use* uses = vb_settings_of(command, &count);
    for (; own && own->name && n + 1 < cap; ++own)
        out[n++] = *own;
    for (size_t i = 0; i < count && n + 3 < cap; ++i) {
        const vb_setting* s = vb_setting_get(uses[i].id);
        int arg = s->kind == VB_SETTING_FLAG || (s->implicit && s->kind == VB_SETTING_ENUM) ? no_argument
                  : s->implicit                                                             ? optional_argument
                                                                                            : required_argument;
        out[n++] = (struct option){s->option, arg, NULL, OPT_SETTING_BASE + 2 * (int)i};
        if (s->negation)
            out[n++] = (struct option){s->negation, no_argument, NULL, OPT_SETTING_BASE + 2 * (int)i + 1};
    }
    struct option common[] = {CLI_COMMON_LONG_OPTIONS};
    for (size_t i = 0; i < sizeof(common) / sizeof(common[0]) && n + 1 < cap; ++i)
        out[n++] = common[i];
    out[n] = (struct option){NULL, 0, NULL, 0};
    return n;
}

int cli_setting_option(const char* command, int opt, const char* arg, void* base, void (*usage)(FILE*),
                       vb_setting_id* id, vb_setting_value* value)
{
    size_t count;
    const vb_setting_use* uses = vb_settings_of(command, &count);
    if (opt < OPT_SETTING_BASE || opt >= OPT_SETTING_BASE + 2 * (int)count)
        return 0;
    const vb_setting_use* u = &uses[(opt - OPT_SETTING_BASE) / 2];
    const vb_setting* s = vb_setting_get(u->id);
    vb_setting_value v = s->def;
    char msg[512];
    if ((opt - OPT_SETTING_BASE) % 2) {
        v.i = s->negation_value;
    } else if (s->kind == VB_SETTING_FLAG) {
        v.i = 1;
    } else if (s->implicit && !arg) {
        v.i = s->implicit_value;
    } else if (s->word && !strcmp(arg, s->word)) { /* --resolution auto, --samples vertices */
        if (u->word_flag >= 0)
            *(int*)((char*)base + u->word_flag) = 1;
        *id = u->id;
        *value = v;
        return 1;
    } else if (!vb_setting_parse(s, arg, &v, msg, sizeof(msg))) {
        cli_usage_error(usage, "%s", msg);
        return -1;
    }
    if (u->word_flag >= 0)
        *(int*)((char*)base + u->word_flag) = 0;
    if (u->given >= 0)
        *(int*)((char*)base + u->given) = 1;
    vb_setting_store(u, base, v);
    *id = u->id;
    *value = v;
    return 1;
}

void cli_settings_help(FILE* f, const char* command, size_t from, size_t to)
{
    size_t count;
    const vb_setting_use* uses = vb_settings_of(command, &count);
    for (size_t i = from; i < to && i < count; ++i)
        fputs(uses[i].help, f);
}

void cli_parser_init(cli_parser* p, const char* command, const struct option* own, const char* shorts, void* base,
                     cli_common* common, void (*usage)(FILE*))
{
    memset(p, 0, sizeof(*p));
    p->command = command;
    p->shorts = shorts;
    p->base = base;
    p->common = common;
    p->usage = usage;
    cli_options_build(command, own, p->longs, sizeof(p->longs) / sizeof(p->longs[0]));
    optind = 1;
    opterr = 0; /* cli_bad_option says what is wrong */
}

int cli_parser_next(cli_parser* p, int argc, char** argv)
{
    size_t count;
    const vb_setting_use* uses = vb_settings_of(p->command, &count);
    for (;;) {
        int opt = getopt_long(argc, argv, p->shorts, p->longs, NULL);
        if (opt == -1)
            return -1;
        if (opt == '?' || (opt == 'h' && p->common)) { /* bad or --help (a manifest line: the caller's) */
            if (opt == 'h')
                p->usage(stdout);
            p->rc = opt == 'h' ? 0 : cli_bad_option(p->usage, argv);
            return CLI_EXIT;
        }
        if (p->common) {
            int c = cli_common_option(p->common, opt, optarg);
            if (c < 0) {
                p->rc = 2;
                return CLI_EXIT;
            }
            if (c > 0)
                continue;
        }
        for (size_t i = 0; i < count && opt < 128; ++i) /* a short option of a setting (-f) */
            if (opt && vb_setting_get(uses[i].id)->short_option == opt)
                opt = OPT_SETTING_BASE + 2 * (int)i;
        int set = cli_setting_option(p->command, opt, optarg, p->base, p->usage, &p->id, &p->value);
        if (set < 0) {
            p->rc = 2;
            return CLI_EXIT;
        }
        if (set == 0)
            return opt; /* the command's own (or '?', 'h') */
        for (size_t i = 0; i < count; ++i)
            if (uses[i].id == p->id && uses[i].offset < 0)
                return CLI_SETTING; /* the command keeps this one itself */
    }
}

int cli_parse_options(int argc, char** argv, const char* command, void* base, cli_common* common, void (*usage)(FILE*))
{
    cli_parser p;
    cli_parser_init(&p, command, NULL, CLI_COMMON_SHORT, base, common, usage);
    int opt = cli_parser_next(&p, argc, argv);
    if (opt == CLI_EXIT)
        return p.rc;
    return opt == -1 ? -1 : cli_bad_option(usage, argv);
}
