/* This file is part of volbake; see vb.h for version/license details */
/* volbake info FILE: describes a volbake input or output (the work is in pipeline/info.c). */
#include "cli.h"

#include <string.h>

void cmd_info_usage(FILE* f)
{
    fprintf(f,
            "usage: volbake info [OPTIONS] FILE\n\n"
            "Describes a volbake input or output, by extension:\n"
            "  .vdb         grids (type, transform, index box, active voxels, zones); a VEUV grid\n"
            "               is also read as bake reads it, a tangent grid as a texture\n"
            "  .ktx2        header, level index, DFD, keys and texel statistics\n"
            "  .raw         its .json and texel statistics\n"
            "  .gltf .glb .obj  primitives, triangles, which need tangents (normal map, TEXCOORD_n)\n"
            "  .png .jpg .tif .tga .exr ...  an image: size, channels, bits, the reader (libpng for\n"
            "               PNG, else OpenImageIO, loaded only then), as a normal map\n"
            "Exit status: 0 ok, 2 unknown extension, 3 invalid file, 4 I/O (missing file).\n\n" CLI_COMMON_HELP);
}

int cmd_info(int argc, char** argv)
{
    cli_common common = {0, 0, -1, 0};
    int rc = cli_parse_options(argc, argv, "info", NULL, &common, cmd_info_usage);
    if (rc >= 0)
        return rc;
    if (argc - optind != 1)
        return cli_usage_error(cmd_info_usage, "expected one file (got %d)", argc - optind);
    vb_info_job job;
    memset(&job, 0, sizeof(job));
    job.path = argv[optind];
    job.generator = cli_generator(&common);

    vb_info_report rep;
    vb_error err = {VB_OK, {0}};
    vb_result r = vb_info_run(&job, &rep, &err);
    if (r != VB_OK)
        return cli_fail(r, &err);
    rc = cli_report_info(&rep, &job, common.json);
    vb_info_report_free(&rep);
    return rc;
}
