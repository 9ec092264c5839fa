"""What every whole-system job test opens and ends with: its programs from the command line (a usage
line and exit status 2 when one is missing), its problems, a work directory of its own, and its
verdict; the work directory is removed once the job passed and kept, and named, when it did not."""
import os
import shutil
import sys
import tempfile

from job_checks import Problems


class JobTest:
    def __init__(self, prefix, programs, usage, work_parent=None):
        """`programs`: how many paths the command line must give; `usage`: the line that says which."""
        if len(sys.argv) < 1 + programs:
            print(f"usage: {usage}", file=sys.stderr)
            raise SystemExit(2)
        self.programs = [os.path.abspath(a) for a in sys.argv[1:1 + programs]]
        self.problems = Problems()
        self.check = self.problems.check
        self.work = tempfile.mkdtemp(prefix=prefix, dir=work_parent)

    def verdict(self, success_line, log_lines=()):
        """Raises SystemExit with every problem found (the work directory kept for whoever looks), or
        prints `success_line` and removes the work directory."""
        if self.problems.found:
            print(f"work directory kept: {self.work}", flush=True)
        else:
            shutil.rmtree(self.work, ignore_errors=True)
        self.problems.verdict(success_line, log_lines)
