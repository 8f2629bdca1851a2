"""nbgrader course configuration: this folder (notebooks/) is the course root.

    nbgrader generate_assignment 03_simple_trajectory    # source/ -> release/ (the student version)
    nbgrader autograde 03_simple_trajectory              # submitted/ -> autograded/
    nbgrader generate_feedback 03_simple_trajectory      # autograded/ -> feedback/ (HTML)
    nbgrader export && python report.py                 # grades.csv, and report.csv beside it

Run the commands from this folder. See the README's "For instructors".
"""

import os

c = get_config()  # noqa: F821  (nbgrader provides it)

# Grading kernels run the arm headless and unpaced: a `%view` cell would otherwise make every run
# take real time. The variable reaches the kernels nbgrader starts.
os.environ.setdefault("JOINTLANG_SPEED", "max")

c.CourseDirectory.root = os.path.dirname(os.path.abspath(__file__))
c.CourseDirectory.source_directory = "source"
c.CourseDirectory.release_directory = "release"
c.CourseDirectory.submitted_directory = "submitted"
c.CourseDirectory.autograded_directory = "autograded"
c.CourseDirectory.feedback_directory = "feedback"

# What replaces a `// BEGIN SOLUTION` ... `// END SOLUTION` region in the student version: a statement
# that stops the program with a sentence a student understands, at the place the code goes.
c.ClearSolutions.code_stub = {
    "jointlang": '// YOUR CODE HERE\nassert(0, "not done yet: write your code here, in place of this line");',
}

# A cell that runs on (an endless loop) is interrupted after this many seconds: it scores 0 and
# grading goes on with the next cell. The slowest correct cell takes about 1 s at full speed.
c.Execute.timeout = 20
c.Execute.interrupt_on_timeout = True

# nbgrader zeroes a graded cell with any stderr output. JointLang writes only warnings there, in gcc's
# form: "In[3]:2:1: warning: ..." where the warning has a place, "warning: ..." where it has none (e.g.
# "warning: polynomials were pushed but StartTimer() was never called"): advice, not failures.
c.IgnorePattern.enabled = True
c.IgnorePattern.pattern = r"^(warning: |\S+:\d+:\d+: warning: )"

# A graded cell the student deleted is put back (with a first line saying so, which the kernel reads as
# a comment) and graded, instead of waiting for a manual grade.
c.OverwriteCells.add_missing_cells = True
