#!/usr/bin/python3
"""molten pipelines: CSV -> VDB -> render, and mesh -> voxelize -> render, into one folder.

  scripts/pipeline.py mesh [options] [-- molten-voxelize rule options]
  scripts/pipeline.py csv  [options] [-- molten-csv2vdb options]

Each run copies the scene into the output folder (default out/<scene name>/) together with the
files it names that sit beside it (textures, meshes), makes the .vdb of its one
AreaLightSource "volume" (always, even when one sits beside the scene) and, in the mesh
pipeline, the .ply of the Shape "plymesh" that light is on (unless it sits beside the scene and
no --mesh is given), and renders the copy to <scene>.exr, <scene>.png and <scene>-stats.json.
Every command, its output, wall and CPU time go to <out>/pipeline.log; the first failing step
stops the run with its exit code and the end of its output.

mesh: the glowing mesh is --mesh FILE (.ply copied; .obj, .off, .stl converted to PLY by
      molten-mesh convert, which --normals asks for area-weighted vertex normals), else the
      scene's own .ply beside it, else a procedural snail from molten-snail (--triangles,
      default 120000). The voxel size comes from the camera of the (resolution-adjusted) scene
      copy: molten-voxelize --camera <copy> --pixels-per-voxel K (default %(ppv)s), with the
      mesh placed as the scene places it, unless --voxel-size or --voxel-resolution is given.
      Arguments after "--" go to molten-voxelize (the emission rule); without them: the height
      rule, brighter at the bottom.
csv:  the grid is --csv FILE (default data/grids/sphere_3x3x3.csv with its conversion options
      when no "--" options are given); arguments after "--" go to molten-csv2vdb.

Options common to both: --scene, --out, --resolution W H (rewrites the copy's Film), --spp,
--seed, --threads, --exposure, --cropwindow, --build DIR (default: build/release, else build/ci).
Run with /usr/bin/python3 (the system Python).
"""

import argparse
import os
import shutil
import subprocess
import sys
import time

import moltenlib

ROOT = moltenlib.ROOT

# The pixels-per-voxel the mesh pipeline uses by default: the voxel is this many pixels wide at
# the part of the mesh nearest the camera. docs/charts/voxel_size.png (scripts/voxel_size_chart.py)
# shows what coarser voxels cost in image error.
DEFAULT_PIXELS_PER_VOXEL = 2.0
# The hero render (scripts/render-hero.sh) aims at relative MSE < 1e-3 and takes voxels half as
# wide, whose error (about 1e-4 in the chart) stays a tenth of that budget.
HERO_PIXELS_PER_VOXEL = 1.0

DEFAULT_HEIGHT_RULE = ["--rule", "height", "--axis", "y", "--bottom-value", "1", "--top-value", "0.2",
                       "--ramp", "smoothstep"]
DEFAULT_CSV = os.path.join(ROOT, "data/grids/sphere_3x3x3.csv")
DEFAULT_CSV_ARGS = ["--voxel-size", "0.6666667", "--origin", "-1", "-1", "-1", "--cell-centered"]
MESH_FORMATS = (".ply", ".obj", ".off", ".stl")
# The tools a build must have to run each pipeline (molten-snail and molten-mesh are checked
# when a step needs them).
PIPELINE_TOOLS = {"mesh": ["voxelize", "render"], "csv": ["csv2vdb", "render"]}


class StepFailed(Exception):
    def __init__(self, message, code):
        super().__init__(message)
        self.code = code


class Log:
    """Runs steps, echoing a one-line header to stdout and everything to the log file."""

    def __init__(self, path):
        self.path = path
        self.file = open(path, "w", encoding="utf-8")
        self.start = time.monotonic()
        self.steps = []  # (name, wall seconds, cpu seconds)

    def note(self, text):
        print(text, flush=True)
        self.file.write(text + "\n")
        self.file.flush()

    def run(self, name, cmd, cwd=None):
        self.note(f"[{time.strftime('%H:%M:%S')}] {name}: {' '.join(cmd)}")
        proc, wall, cpu = moltenlib.run_timed(cmd, cwd=cwd, stdout=subprocess.PIPE,
                                              stderr=subprocess.STDOUT, text=True, errors="replace")
        self.file.write(proc.stdout)
        self.file.write(f"  -> exit {proc.returncode}, wall {wall:.2f} s, cpu {cpu:.2f} s\n")
        self.file.flush()
        self.steps.append((name, wall, cpu))
        if proc.returncode != 0:
            tail = "\n".join(proc.stdout.rstrip().splitlines()[-15:])
            print(tail, file=sys.stderr)
            raise StepFailed(f"pipeline: step '{name}' failed with exit code {proc.returncode} "
                             f"(command and output in {self.path})", proc.returncode)
        return proc.stdout

    def summary(self):
        wall = time.monotonic() - self.start
        cpu = sum(s[2] for s in self.steps)
        self.note(f"total: wall {wall:.1f} s, cpu {cpu:.1f} s ("
                  + ", ".join(f"{n} {w:.1f}/{c:.1f}" for n, w, c in self.steps) + " wall/cpu s)")


def read_scene(args):
    """The scene's text, with --resolution applied."""
    with open(args.scene, encoding="utf-8") as f:
        text = f.read()
    if args.resolution:
        text = moltenlib.set_resolution(text, args.resolution[0], args.resolution[1], args.scene)
    return text


def glowing_files(text, scene):
    """(grid, shape type, shape's filename or None) of the scene's one AreaLightSource "volume":
    its "string filename" and the first Shape after it, which it lights."""
    lights, grid, pending = [], None, False
    for directive, kind, name in moltenlib.scene_directives(text):
        if directive == "AreaLightSource":
            pending = kind == "volume"
            grid = name
        elif directive == "Shape" and pending:
            lights.append((grid, kind, name))
            pending = False
    if len(lights) != 1 or lights[0][0] is None:
        sys.exit(f"pipeline: {scene} must have exactly one AreaLightSource \"volume\" with a "
                 f"\"string filename\" before the Shape it lights; found {len(lights)}")
    return lights[0]


def prepare_scene(args, log, text, made):
    """Copies the scene text and the files it names that sit beside it into args.out, except
    `made` (the names this run makes). Fails on a named file that is neither. Returns the copy."""
    source_dir = os.path.dirname(os.path.abspath(args.scene))
    for directive, kind, name in moltenlib.scene_directives(text):
        if name is None or directive == "Film" or os.path.isabs(name) or name in made:
            continue
        source = os.path.join(source_dir, name)
        if not os.path.exists(source):
            sys.exit(f"pipeline: {args.scene} names {name} ({directive} \"{kind}\"), which is not "
                     f"beside it and which the pipeline does not make")
        target = os.path.join(args.out, name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(source, target)
        log.note(f"copied {os.path.relpath(source, ROOT)} -> {target}")
    for name in made:
        os.makedirs(os.path.dirname(os.path.join(args.out, name)), exist_ok=True)
    copy = os.path.join(args.out, os.path.basename(args.scene))
    moltenlib.write_text(copy, text)
    log.note(f"scene: {copy}" + (f" (Film {args.resolution[0]}x{args.resolution[1]})" if args.resolution else ""))
    return copy


def render(args, build, log, scene_copy):
    stem = os.path.splitext(os.path.basename(scene_copy))[0]
    exr = os.path.join(args.out, stem + ".exr")
    png = os.path.join(args.out, stem + ".png")
    stats = os.path.join(args.out, stem + "-stats.json")
    cmd = [moltenlib.tool(build, "render"), scene_copy, "--outfile", exr, "--png", png, "--stats", stats,
           "--quiet"]
    if args.spp:
        cmd += ["--spp", str(args.spp)]
    if args.seed is not None:
        cmd += ["--seed", str(args.seed)]
    if args.threads:
        cmd += ["--nthreads", str(args.threads)]
    if args.exposure:
        cmd += ["--exposure", str(args.exposure)]
    if args.cropwindow:
        cmd += ["--cropwindow"] + [str(v) for v in args.cropwindow]
    if args.light_cache:
        cmd += ["--light-cache", args.light_cache]
    if args.checkpoint_interval:
        cmd += ["--checkpoint-interval", str(args.checkpoint_interval)]
    log.run("render", cmd)
    log.note(f"picture: {png} (float image: {exr}, statistics: {stats})")
    return exr


def place_mesh(args, build, log, mesh):
    """--mesh into the scene's .ply: copied, or converted by molten-mesh (other formats, --normals)."""
    ext = os.path.splitext(args.mesh)[1].lower()
    if ext not in MESH_FORMATS:
        sys.exit(f"pipeline: --mesh {args.mesh}: not a mesh format the tools read "
                 f"({', '.join(MESH_FORMATS)})")
    if ext == ".ply" and not args.normals:
        shutil.copyfile(args.mesh, mesh)
        log.note(f"mesh: copied {args.mesh} -> {mesh}")
    else:
        log.run("mesh", [moltenlib.tool(build, "mesh"), "convert", args.mesh, mesh]
                + (["--normals"] if args.normals else []))


def run_mesh(args, extra, build, log):
    text = read_scene(args)
    grid_name, shape, mesh_name = glowing_files(text, args.scene)
    if shape != "plymesh" or mesh_name is None:
        sys.exit(f"pipeline: {args.scene}: the mesh pipeline needs its AreaLightSource \"volume\" "
                 f"on a Shape \"plymesh\" with a \"string filename\" (found Shape \"{shape}\")")
    beside = os.path.join(os.path.dirname(os.path.abspath(args.scene)), mesh_name)
    make_mesh = bool(args.mesh) or not os.path.exists(beside)
    scene_copy = prepare_scene(args, log, text, {grid_name} | ({mesh_name} if make_mesh else set()))
    mesh = os.path.join(args.out, mesh_name)
    grid = os.path.join(args.out, grid_name)
    if args.mesh:
        place_mesh(args, build, log, mesh)
    elif make_mesh:
        log.run("snail", [moltenlib.tool(build, "snail"), "-o", mesh, "--triangles", str(args.triangles)])
    if args.voxel_size:
        size = ["--voxel-size", str(args.voxel_size)]
    elif args.voxel_resolution:
        size = ["--resolution", str(args.voxel_resolution)]
    else:
        size = ["--camera", scene_copy, "--pixels-per-voxel", str(args.pixels_per_voxel)]
    cmd = [moltenlib.tool(build, "voxelize"), mesh, "-o", grid, "--quiet"] + size + (extra or DEFAULT_HEIGHT_RULE)
    if args.threads:
        cmd += ["--threads", str(args.threads)]
    log.run("voxelize", cmd)
    return render(args, build, log, scene_copy)


def run_csv(args, extra, build, log):
    text = read_scene(args)
    grid_name = glowing_files(text, args.scene)[0]
    scene_copy = prepare_scene(args, log, text, {grid_name})
    csv = args.csv or DEFAULT_CSV
    options = extra if (extra or args.csv) else DEFAULT_CSV_ARGS
    log.run("csv2vdb", [moltenlib.tool(build, "csv2vdb"), csv, os.path.join(args.out, grid_name),
                        "--summary", "--quiet"] + options)
    return render(args, build, log, scene_copy)


def parser():
    p = argparse.ArgumentParser(
        prog="scripts/pipeline.py",
        description=__doc__ % {"ppv": DEFAULT_PIXELS_PER_VOXEL},
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="pipeline", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--scene", help="pbrt scene in data/scenes/ (default: per pipeline)")
    common.add_argument("--out", help="output folder (default: out/<scene name>)")
    common.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"),
                        help="render (and, in the mesh pipeline, choose voxels) at this Film size")
    common.add_argument("--spp", type=int, help="samples per pixel (default: the scene's)")
    common.add_argument("--seed", type=int, help="random seed (default: the scene's)")
    common.add_argument("--threads", type=int, help="worker threads (default: all cores)")
    common.add_argument("--exposure", type=float, help="PNG exposure in stops")
    common.add_argument("--cropwindow", type=float, nargs=4, metavar=("X0", "X1", "Y0", "Y1"),
                        help="render only this NDC window of the frame")
    common.add_argument("--light-cache", metavar="FILE",
                        help="molten-render's per-face power cache: written if absent, else read")
    common.add_argument("--checkpoint-interval", type=float, metavar="SECONDS",
                        help="molten-render writes the image so far this often (for --resume)")
    moltenlib.add_build_option(common)
    mesh = sub.add_parser("mesh", parents=[common], help="mesh -> molten-voxelize -> molten-render",
                          description="mesh -> molten-voxelize -> molten-render; arguments after "
                          "'--' go to molten-voxelize (default: " + " ".join(DEFAULT_HEIGHT_RULE) + ")")
    mesh.add_argument("--mesh", help="closed mesh to voxelize and render: .ply, .obj, .off or .stl "
                      "(default: the scene's .ply beside it, else generate the snail)")
    mesh.add_argument("--normals", action="store_true",
                      help="give --mesh area-weighted vertex normals (molten-mesh convert --normals)")
    mesh.add_argument("--triangles", type=int, default=120000, help="snail triangles (default 120000)")
    mesh.add_argument("--pixels-per-voxel", type=float, default=DEFAULT_PIXELS_PER_VOXEL,
                      help="voxel width in pixels at the mesh's nearest point (default %(default)s)")
    mesh.add_argument("--voxel-size", type=float, help="fixed voxel size instead of the camera's")
    mesh.add_argument("--voxel-resolution", type=int, help="voxels across the mesh instead of the camera's")
    csv = sub.add_parser("csv", parents=[common], help="CSV -> molten-csv2vdb -> molten-render",
                         description="CSV -> molten-csv2vdb -> molten-render; arguments after '--' "
                         "go to molten-csv2vdb")
    csv.add_argument("--csv", help="CSV grid (default: data/grids/sphere_3x3x3.csv)")
    return p


def main(argv):
    extra = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1:]
    args = parser().parse_args(argv)
    default_scene = {"mesh": "snail.pbrt", "csv": "sphere-grid.pbrt"}[args.pipeline]
    args.scene = args.scene or os.path.join(ROOT, "data/scenes", default_scene)
    if not os.path.isfile(args.scene):
        sys.exit(f"pipeline: no scene {args.scene}")
    args.out = args.out or os.path.join(ROOT, "out", os.path.splitext(os.path.basename(args.scene))[0])
    build = moltenlib.find_build(args.build, PIPELINE_TOOLS[args.pipeline])
    os.makedirs(args.out, exist_ok=True)
    log = Log(os.path.join(args.out, "pipeline.log"))
    log.note(f"pipeline {args.pipeline}: {' '.join(sys.argv)}\ntools: {build}/apps")
    try:
        (run_mesh if args.pipeline == "mesh" else run_csv)(args, extra, build, log)
    except StepFailed as e:
        log.note(str(e))
        return e.code
    log.summary()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
