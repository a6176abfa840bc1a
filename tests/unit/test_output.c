/* This file is part of volbake; see vb.h for version/license details */
/* Atomic outputs (src/io/io_file.c): the registry of temporaries a signal removes has no
 * fixed size, a failed open unregisters nothing else, the temporary's name does not grow
 * with the output's name, and the mode follows the umask (issue 10, items 6 and 15). */
#define _POSIX_C_SOURCE 200809L
#include "unit.h"

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

/* A fresh empty folder under the scratch directory. */
static const char* fresh_dir(const char* name)
{
    static char dir[600];
    snprintf(dir, sizeof(dir), "%s/output_%s_%ld", unit_tmpdir(), name, (long)getpid());
    mkdir(dir, 0777);
    return dir;
}

static int count_entries(const char* dir)
{
    DIR* d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    struct dirent* e;
    while ((e = readdir(d)) != NULL)
        n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    closedir(d);
    return n;
}

/* In a child: opens `count` outputs (and a failing open when fail_open), then dies of
 * SIGTERM with every temporary open.  Returns the folder's entries after the child died. */
static int entries_after_signal(const char* dir, int count, int fail_open)
{
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        vb_output_init();
        vb_error err = {VB_OK, {0}};
        for (int i = 0; i < count; ++i) {
            char path[700];
            snprintf(path, sizeof(path), "%s/out%03d.ktx2", dir, i);
            vb_output* o = NULL;
            if (vb_output_open(path, &o, &err) != VB_OK)
                _exit(10);
            fputs("partial", vb_output_file(o));
            fflush(vb_output_file(o));
            if (i == 0 && fail_open) { /* a failed open must unregister nothing */
                vb_output* bad = NULL;
                if (vb_output_open("/nonexistent-folder/x.ktx2", &bad, &err) == VB_OK)
                    _exit(11);
            }
        }
        if (count_entries(dir) != count)
            _exit(12);
        raise(SIGTERM);
        _exit(13);
    }
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFSIGNALED(status)); /* died of the signal, as without a handler */
    assert_int_equal(WTERMSIG(status), SIGTERM);
    return count_entries(dir);
}

static void many_temporaries_removed(void** state)
{
    (void)state;
    /* the old registry had 64 fixed slots: the 65th temporary and later survived */
    assert_int_equal(entries_after_signal(fresh_dir("many"), 200, 0), 0);
}

static void failed_open_keeps_slot_zero(void** state)
{
    (void)state;
    /* the old code unregistered slot 0 on a failed open: output 0's temporary survived */
    assert_int_equal(entries_after_signal(fresh_dir("slot0"), 1, 1), 0);
}

static void long_name_and_mode(void** state)
{
    (void)state;
    const char* dir = fresh_dir("long");
    char name[256], path[1000];
    memset(name, 'n', 250);
    memcpy(name + 250, ".ktx2", 6); /* 255 bytes: NAME_MAX */
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    vb_error err = {VB_OK, {0}};
    mode_t old = umask(027);
    assert_int_equal(vb_file_write_atomic(path, "abc", 3, &err), VB_OK);
    umask(old);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal((int)st.st_size, 3);
    /* no vb_output_init in this process: the umask is read without being changed */
    assert_int_equal((int)(st.st_mode & 0777), 0640);
    assert_int_equal(count_entries(dir), 1);
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(long_name_and_mode),
        cmocka_unit_test(many_temporaries_removed),
        cmocka_unit_test(failed_open_keeps_slot_zero),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
