/* libFuzzer harness: the INI configuration parser must return 0 or 2 with a message on any
 * input, never crash, hang, read out of bounds or hit undefined behaviour. */
#include <stdlib.h>
#include <string.h>
#include "config.h"

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t n);

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t n)
{
    static skein_cfg cfg;
    char err[SKEIN_CFG_ERR_MAX];
    char *text = malloc(n + 1);
    int rc;
    if (!text)
        return 0;
    memcpy(text, data, n);
    text[n] = 0;
    rc = skein_cfg_load_string("fuzz.ini", text, &cfg, err, sizeof err);
    if (rc != 0 && (rc != 2 || !err[0]))
        abort(); /* every rejection must say why */
    free(text);
    return 0;
}
