"""``eigenmotion view``: motions, demo tasks and benchmark trials in the browser (viser).

Optional: needs the ``viewer`` extra (``pip install eigenmotion[viewer]``). Reading the files
(:func:`~eigenmotion.viewer.content.load_content`) needs only numpy; the server needs viser.
"""

from eigenmotion.viewer.content import ViewContent, load_content
from eigenmotion.viewer.trajectory_file import Motion, read_trajectory

__all__ = ["Motion", "ViewContent", "load_content", "read_trajectory"]
