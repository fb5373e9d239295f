"""pedtrack_cpp and the models CLI import without torch; models then say what to install."""

import subprocess
import sys
import textwrap


def test_import_without_torch():
    code = textwrap.dedent("""
        import sys

        class Block:
            def find_spec(self, name, path=None, target=None):
                if name.split(".")[0] in ("torch", "torchvision"):
                    raise ModuleNotFoundError(f"No module named {name!r}")

        sys.meta_path.insert(0, Block())
        import argparse
        import pedtrack_cpp
        from pedtrack_cpp.models import cli, defaults
        parser = argparse.ArgumentParser()
        cli.add_subcommands(parser.add_subparsers())
        assert defaults.CROP_SIZE == (224, 96)
        try:
            from pedtrack_cpp.models import EmbeddingNet
        except ImportError as exc:
            print(exc)
        assert "torch" not in sys.modules
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "pip install 'pedtrack-cpp[models]'" in out.stdout
