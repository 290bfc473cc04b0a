#include "skein.h"

const char *skein_status_str(skein_status s)
{
    switch (s) {
#define SKEIN_STATUS_CASE_(name, value, text) case name: return text;
        SKEIN_STATUS_LIST(SKEIN_STATUS_CASE_)
#undef SKEIN_STATUS_CASE_
    default: return "unknown status";
    }
}

const char *skein_status_name(skein_status s)
{
    switch (s) {
#define SKEIN_STATUS_CASE_(name, value, text) case name: return #name;
        SKEIN_STATUS_LIST(SKEIN_STATUS_CASE_)
#undef SKEIN_STATUS_CASE_
    default: return "SKEIN_STATUS_UNKNOWN";
    }
}
