"""Where the LIGGGHTS reference cases are: ../shared/reference/liggghts from the repository root
(shared/reference/liggghts/README.md). From a git worktree elsewhere, the same path from the main
checkout (the directory holding the common .git) is tried next. Used by bench/vs_liggghts and
bench/step0_vs_liggghts; both take --reference DIR to override it."""
import os
import subprocess

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REFERENCE_REL = os.path.join("..", "shared", "reference", "liggghts")


def default_reference():
    """The first existing candidate folder (or the first candidate, for the error message)."""
    roots = [REPO]
    try:
        common = subprocess.run(["git", "-C", REPO, "rev-parse", "--path-format=absolute", "--git-common-dir"],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, universal_newlines=True).stdout.strip()
        if common:
            roots.append(os.path.dirname(common))
    except OSError:
        pass
    paths = [os.path.normpath(os.path.join(r, REFERENCE_REL)) for r in roots]
    return next((p for p in paths if os.path.isdir(p)), paths[0])
