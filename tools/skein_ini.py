#!/usr/bin/env python3
"""run.ini (and any skein INI) as {section: {key: value string}}, standard library only, shared
by skein_load.py (numpy) and the standard-library tools (carpet_splay.py, carpet_axis_cells.py)."""
import re


def read_config(path):
    """run.ini as {section: {key: value string}}; repeated sections ([fiber]) become lists."""
    out, sec = {}, None
    with open(path) as f:
        for line in f:
            line = line.split(";")[0].split("#")[0].strip()
            if not line:
                continue
            m = re.match(r"\[(\w+)\]$", line)
            if m:
                sec = {}
                name = m.group(1)
                if name in out:
                    if not isinstance(out[name], list):
                        out[name] = [out[name]]
                    out[name].append(sec)
                else:
                    out[name] = sec
            elif "=" in line and sec is not None:
                k, v = [s.strip() for s in line.split("=", 1)]
                sec[k] = v
    return out
