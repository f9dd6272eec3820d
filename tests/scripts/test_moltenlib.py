#!/usr/bin/python3
"""scripts/moltenlib.py: the scene edits change exactly what they name and refuse what they cannot
do with the message a user sees; an atomic write leaves the old file whole when it fails; the
build lookup takes the first folder with every tool and names the missing ones."""

import os
import stat
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import moltenlib  # noqa: E402

SCENE = """# a comment naming "string filename" "nothing.ply"
Film "rgb" "integer xresolution" [ 640 ] "integer yresolution" 480 "string filename" "out.exr"
Integrator "path" "integer maxdepth" 5
WorldBegin
AttributeBegin
  AreaLightSource "volume" "string filename" "glow.vdb" "integer powersamples" 16
  Shape "plymesh" "string filename" [ "glass.ply" ]
AttributeEnd
"""


class SceneEdits(unittest.TestCase):
    def test_set_resolution_replaces_both_values_and_nothing_else(self):
        text = moltenlib.set_resolution(SCENE, 32, 24, "scene.pbrt")
        self.assertIn('"integer xresolution" [ 32 ] "integer yresolution" 24', text)
        self.assertEqual(text.replace("[ 32 ]", "[ 640 ]").replace(" 24 ", " 480 "), SCENE)

    def test_set_resolution_refuses_a_film_without_them(self):
        with self.assertRaises(SystemExit) as e:
            moltenlib.set_resolution('Film "rgb"\nWorldBegin\n', 8, 8, "nofilm.pbrt")
        self.assertIn('nofilm.pbrt: expected one "integer xresolution" to replace, found 0',
                      str(e.exception))

    def test_set_params_moves_a_parameter_to_the_directive(self):
        text = moltenlib.set_params(SCENE, 'Integrator "path"', {"integer maxdepth": "[8]"})
        self.assertIn('Integrator "path" "integer maxdepth" [8]', text)
        self.assertEqual(text.count("maxdepth"), 1)

    def test_set_params_refuses_a_scene_without_the_directive(self):
        with self.assertRaises(SystemExit) as e:
            moltenlib.set_params(SCENE, 'Sampler "halton"', {"integer pixelsamples": "[4]"})
        self.assertIn('the scene has no Sampler "halton" line', str(e.exception))

    def test_scene_directives_skip_comments(self):
        self.assertEqual(moltenlib.scene_directives(SCENE), [
            ("Film", "rgb", "out.exr"), ("Integrator", "path", None), ("WorldBegin", None, None),
            ("AttributeBegin", None, None), ("AreaLightSource", "volume", "glow.vdb"),
            ("Shape", "plymesh", "glass.ply"), ("AttributeEnd", None, None)])

    def test_resolve_files_makes_only_existing_files_absolute(self):
        with tempfile.TemporaryDirectory() as d:
            open(os.path.join(d, "glass.ply"), "w").close()
            text = moltenlib.resolve_files(SCENE, [d])
        self.assertIn(f'"string filename" [ "{os.path.join(d, "glass.ply")}" ]', text)
        self.assertIn('"string filename" "glow.vdb"', text)

    def test_empty_world_keeps_camera_and_film(self):
        self.assertEqual(moltenlib.empty_world(SCENE), SCENE.split("WorldBegin")[0] + "WorldBegin\n")


class AtomicWrites(unittest.TestCase):
    def test_a_failed_write_leaves_the_old_file_and_no_temporary(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "chart.csv")
            moltenlib.write_text(path, "old\n")

            def half_written(tmp):
                with open(tmp, "w") as f:
                    f.write("new, but")
                raise OSError("disk full")
            with self.assertRaises(OSError):
                moltenlib.write_atomically(path, half_written)
            self.assertEqual(os.listdir(d), ["chart.csv"])
            with open(path) as f:
                self.assertEqual(f.read(), "old\n")

    def test_write_rows_writes_the_named_columns(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "sub", "rows.csv")
            moltenlib.write_rows(path, [{"a": 1, "b": 2, "extra": 3}], ["b", "a"])
            with open(path, newline="") as f:
                self.assertEqual(f.read(), "b,a\r\n2,1\r\n")  # the csv module's line ends


class BuildLookup(unittest.TestCase):
    def make_build(self, root, names):
        for name in names:
            path = moltenlib.tool_path(root, name)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            open(path, "w").close()
            os.chmod(path, stat.S_IRWXU)

    def test_an_explicit_build_with_every_tool_is_taken(self):
        with tempfile.TemporaryDirectory() as d:
            self.make_build(d, ["render", "imgtool"])
            self.assertEqual(moltenlib.find_build(d, ["render", "imgtool"]), d)

    def test_a_missing_tool_is_named_with_its_build_command(self):
        with tempfile.TemporaryDirectory() as d:
            self.make_build(d, ["render"])
            with self.assertRaises(SystemExit) as e:
                moltenlib.find_build(d, ["render", "exr2npy"])
        self.assertIn(f"no build with molten-render, molten-exr2npy in {d}", str(e.exception))
        self.assertIn("--target molten-render molten-exr2npy", str(e.exception))


if __name__ == "__main__":
    unittest.main()
