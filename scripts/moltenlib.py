#!/usr/bin/python3
"""What every molten script shares: finding the build and its tools, running a tool, writing
outputs atomically, and reading and editing pbrt scene text.

Standard library only, so that molten-farm can use it on cluster nodes without numpy; the
chart helpers built on it (renders as numpy images, error metrics, test geometry) are in
chartlib.py. Python scripts import it (bench/ scripts put scripts/ on sys.path first); shell
scripts ask it for the build folder:

  /usr/bin/python3 scripts/moltenlib.py build [--build DIR] TOOL...
      prints the build folder that holds every TOOL (render, imgtool, ...: the names of
      EXECUTABLES below), or fails naming what is missing
"""

import argparse
import csv
import json
import os
import re
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Where each executable sits inside a build folder.
EXECUTABLES = {
    "render": "apps/render/molten-render",
    "imgtool": "apps/imgtool/molten-imgtool",
    "csv2vdb": "apps/csv2vdb/molten-csv2vdb",
    "mesh": "apps/mesh/molten-mesh",
    "snail": "apps/snail/molten-snail",
    "voxelize": "apps/voxelize/molten-voxelize",
    "exr2npy": "bench/charts/molten-exr2npy",
    "line_integrals": "bench/grid/bench_line_integrals",
    "midpoint_stability": "bench/grid/bench_midpoint_stability",
    "gen_sparse_csv": "bench/csv2vdb/molten-bench-gen-sparse-csv",
    "mesh_to_level_set": "bench/voxelize/molten-bench-mesh-to-level-set",
    "bench_render": "bench/render/molten-bench-render",
}
# The builds looked in, in this order, when no build folder is given.
PRESETS = ("release", "ci")


def fail(message):
    """Ends the script with '<script name>: message' on stderr and exit status 1."""
    sys.exit(f"{os.path.splitext(os.path.basename(sys.argv[0]))[0]}: {message}")


# --- the build and its tools -------------------------------------------------------------------

def preset_builds():
    """build/release and build/ci of this checkout."""
    return [os.path.join(ROOT, "build", preset) for preset in PRESETS]


def tool_path(build, name):
    return os.path.join(build, EXECUTABLES[name])


def build_hint(names):
    targets = " ".join(os.path.basename(EXECUTABLES[n]) for n in names)
    return f"cmake --preset release && cmake --build --preset release --target {targets}"


def find_build(explicit=None, needs=("render",)):
    """The build folder to run tools from: `explicit` (a script's --build) when given, else the
    first of build/release and build/ci that holds every tool named in `needs`. Ends the script,
    naming the folders and the tools, when none does."""
    candidates = [os.path.abspath(explicit)] if explicit else preset_builds()
    for build in candidates:
        if all(os.access(tool_path(build, name), os.X_OK) for name in needs):
            return build
    names = ", ".join(os.path.basename(EXECUTABLES[n]) for n in needs)
    fail(f"no build with {names} in {' or '.join(candidates)}; build first: {build_hint(needs)}")


def add_build_option(parser):
    """--build DIR, also spelled --build-dir: every script's choice of build folder."""
    parser.add_argument("--build", "--build-dir", dest="build", metavar="DIR",
                        help="build folder to run the tools from (default: build/release, else "
                        "build/ci, whichever has them)")


def tool(build, name):
    """The path of one tool in `build`; ends the script when it is not built."""
    path = tool_path(build, name)
    if not os.access(path, os.X_OK):
        fail(f"{path}: no such executable; build it first: {build_hint([name])}")
    return path


# --- running a tool ----------------------------------------------------------------------------

def run(cmd, echo=False, **kwargs):
    """Runs a command to its end and returns its standard output; a failure ends the script
    with the command and its standard error. `echo`: print the command to stderr first."""
    if echo:
        print("  " + " ".join(cmd), file=sys.stderr, flush=True)
    proc = subprocess.run(cmd, capture_output=True, text=True, **kwargs)
    if proc.returncode != 0:
        fail(f"failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr}")
    return proc.stdout


def run_timed(cmd, check=False, **kwargs):
    """Runs a command to its end: (the CompletedProcess, wall seconds, CPU seconds). CPU time is
    user + system of the child and its threads (getrusage): on a machine shared with other
    jobs it says more about the work than wall time. `check`: a failure ends the script."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    proc = subprocess.run(cmd, **kwargs)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if check and proc.returncode != 0:
        fail(f"failed ({proc.returncode}): {' '.join(cmd)}")
    return proc, wall, cpu


# --- atomic writes -----------------------------------------------------------------------------

def write_atomically(path, write):
    """Calls write(temporary path) and renames the file it wrote to `path`: readers see the old
    file or the whole new one, and a failure leaves neither a partial file nor the temporary."""
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, f".{os.path.basename(path)}.{os.getpid()}.tmp")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_text(path, text):
    def write(tmp):
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
    write_atomically(path, write)


def write_json(path, value):
    write_text(path, json.dumps(value, indent=1) + "\n")


def write_rows(path, rows, columns):
    """A CSV file of dictionaries: one column per name in `columns`, other keys ignored."""
    def write(tmp):
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
    write_atomically(path, write)


def save_figure(fig, path):
    """A matplotlib figure as PNG at the charts' 110 dpi."""
    write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


# --- scene text --------------------------------------------------------------------------------

def strip_comments(text):
    """The scene text without its '#' comments (the project's scenes have no '#' in strings)."""
    return re.sub(r"#[^\n]*", "", text)


def scene_tokens(text):
    """pbrt tokens of a scene text: quoted strings, brackets, bare words; comments dropped."""
    return re.findall(r'"[^"]*"|\[|\]|[^\s\[\]"]+', strip_comments(text))


def scene_directives(text):
    """(directive, type, "string filename" or None) for every directive of the scene."""
    tokens = scene_tokens(text)
    found = []
    for i, tok in enumerate(tokens):
        if not tok.startswith('"') and tok[:1].isupper():
            kind = tokens[i + 1].strip('"') if i + 1 < len(tokens) and tokens[i + 1].startswith('"') else None
            found.append([tok, kind, None])
        elif tok == '"string filename"' and found:
            j = i + 1 + (tokens[i + 1] == "[" if i + 1 < len(tokens) else 0)
            if j < len(tokens) and tokens[j].startswith('"'):
                found[-1][2] = tokens[j].strip('"')
    return [tuple(d) for d in found]


def replace_param(text, name, value, where):
    """The scene text with the number of its one `name` parameter (e.g. 'integer xresolution')
    replaced by `value`; ends the script, naming `where`, unless there is exactly one."""
    pattern = r'("' + re.escape(name) + r'"\s*\[?\s*)[-+.\deE]+'
    text, n = re.subn(pattern, lambda m: m.group(1) + str(value), text)
    if n != 1:
        fail(f"{where}: expected one \"{name}\" to replace, found {n}")
    return text


def set_resolution(text, width, height, where):
    """The scene text with its Film's x and y resolution replaced (both must be there)."""
    text = replace_param(text, "integer xresolution", width, where)
    return replace_param(text, "integer yresolution", height, where)


# A parameter value in pbrt syntax: [ ... ], "string" or a bare number/bool.
_VALUE = r'(?:\[[^\]]*\]|"[^"]*"|[^\s\]"\[]+)'


def set_params(text, directive, params):
    """Every `directive` (e.g. 'AreaLightSource "volume"', 'Integrator "path"') gets `params`
    ({'string integration': '"midpoint"', ...}); earlier values of those parameters anywhere in
    the text are removed (their names are specific to these directives)."""
    for name in params:
        text = re.sub(r'"' + re.escape(name) + r'"\s*' + _VALUE, "", text)
    added = " ".join(f'"{name}" {value}' for name, value in params.items())
    text, count = re.subn(re.escape(directive), lambda m: m.group(0) + " " + added, text)
    if count == 0:
        fail(f"the scene has no {directive} line to set {added} on")
    return text


def resolve_files(text, search_dirs):
    """Relative "string filename" values that exist in one of `search_dirs` become absolute, so
    a variant written elsewhere finds the scene's meshes, grids and textures."""
    def absolute(m):
        name = m.group(2)
        if not os.path.isabs(name):
            for d in search_dirs:
                if os.path.exists(os.path.join(d, name)):
                    return m.group(1) + '"' + os.path.abspath(os.path.join(d, name)) + '"'
        return m.group(0)
    return re.sub(r'("string filename"\s*\[?\s*)"([^"]*)"', absolute, text)


def empty_world(text):
    """The scene up to WorldBegin with nothing after it: its camera and film render black."""
    return text.split("WorldBegin")[0] + "WorldBegin\n"


def main(argv):
    p = argparse.ArgumentParser(prog="scripts/moltenlib.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="print the build folder that holds the tools")
    add_build_option(b)
    b.add_argument("tools", nargs="+", choices=list(EXECUTABLES), metavar="TOOL")
    args = p.parse_args(argv)
    print(find_build(args.build, args.tools))


if __name__ == "__main__":
    main(sys.argv[1:])
