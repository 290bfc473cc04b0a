/* Writes a small valid checkpoint (seed corpus for fuzz_checkpoint). */
#include <stdio.h>
#include <string.h>
#include "checkpoint.h"

int main(int argc, char **argv)
{
    skein_tool_ckpt_info info;
    unsigned char payload[64];
    char err[512];
    size_t i;
    if (argc < 2)
        return 2;
    memset(&info, 0, sizeof info);
    strcpy(info.model, "fibers");
    info.step = 10;
    info.t = 0.5;
    for (i = 0; i < sizeof payload; i++)
        payload[i] = (unsigned char)(i * 7);
    if (skein_tool_ckpt_write(argv[1], &info, payload, sizeof payload, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    return 0;
}
