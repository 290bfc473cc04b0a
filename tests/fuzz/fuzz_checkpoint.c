/* libFuzzer harness: the checkpoint reader must reject any malformed file with exit code 2
 * and a message, never crash or read out of bounds. Seeds include a valid checkpoint. */
#include <stdlib.h>
#include <string.h>
#include "checkpoint.h"

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t n);

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t n)
{
    skein_tool_ckpt_info info;
    const unsigned char *payload;
    size_t len;
    char err[512];
    int rc = skein_tool_ckpt_parse("fuzz.skc", data, n, &info, &payload, &len, err, sizeof err);
    if (rc == 0) {
        volatile unsigned char sink = 0;
        size_t i;
        if (payload + len != data + n)
            abort(); /* the payload must be exactly the rest of the file */
        for (i = 0; i < len; i++)
            sink ^= payload[i];
        (void)sink;
    } else if (rc != 2 || !err[0]) {
        abort();
    }
    return 0;
}
