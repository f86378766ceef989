"""Built-in specimens: pure numpy float code, batched, in the note's convention.

``BUILTIN_TARGETS`` maps each built-in name to its Target: the seed note's formulas
(``note-*``, see ``note`` and ``note_group``), the accurate control ``careful`` and the
known-bad variants (``bad-*``, see ``known_bad``, ``manifold_bad`` and ``euler_bad``), each
documented with the regime where it breaks.
"""

from __future__ import annotations

from verify.targets.base import Target
from verify.targets.specimens import careful, euler_bad, known_bad, manifold_bad, note, note_group

BUILTIN_TARGETS: dict[str, Target] = {
    t.name: t
    for t in (*note.TARGETS, *note_group.TARGETS, *careful.TARGETS, *known_bad.TARGETS,
              *manifold_bad.TARGETS, *euler_bad.TARGETS)
}
