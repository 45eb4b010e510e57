"""The works the article cites (:mod:`prr3.article.site`), one entry each.

A notebook cites an entry in its Markdown as ``[@key]`` (several:
``[@key1; @key2]``); the article numbers the cited entries in order of first
citation and links each citation to its entry.  The reproduced paper is
``chablat2002``; the others are the works its introduction and sections 2-3
build on (the condition number as a design criterion, the characteristic
length, the global conditioning index, singularities and working modes of
parallel manipulators).
"""
from __future__ import annotations

import html
from dataclasses import dataclass

__all__ = ["Reference", "REFERENCES", "reference"]


@dataclass(frozen=True)
class Reference:
    """One bibliography entry.

    Attributes
    ----------
    key : str        citation key, as in ``[@key]``.
    authors : str    as printed ("D. Chablat, S. Caro, ...").
    title : str
    venue : str      journal with volume(issue) and pages, or proceedings, or publisher.
    year : int
    url : str or None   a link to the work (shown as a link, never loaded).
    """

    key: str
    authors: str
    title: str
    venue: str
    year: int
    url: str | None = None

    def html(self) -> str:
        """The entry as an HTML fragment (title in quotes, venue in italics)."""
        out = f"{html.escape(self.authors)}, “{html.escape(self.title)}”, <i>{html.escape(self.venue)}</i>, {self.year}."
        if self.url:
            out += f' <a href="{html.escape(self.url)}">{html.escape(self.url)}</a>'
        return out


REFERENCES = (
    Reference("chablat2002", "D. Chablat, S. Caro, P. Wenger, J. Angeles",
              "The isoconditioning loci of planar three-DOF parallel manipulators",
              "Proceedings of the ASME Design Engineering Technical Conferences (DETC 2002), Montreal, Canada", 2002),
    Reference("salisbury1982", "J. K. Salisbury, J. J. Craig",
              "Articulated hands: force control and kinematic issues",
              "The International Journal of Robotics Research 1(1), 4–17", 1982),
    Reference("angeles1992", "J. Angeles, C. S. López-Cajún",
              "Kinematic isotropy and the conditioning index of serial robotic manipulators",
              "The International Journal of Robotics Research 11(6), 560–571", 1992),
    Reference("gosselin1991", "C. Gosselin, J. Angeles",
              "A global performance index for the kinematic optimization of robotic manipulators",
              "Journal of Mechanical Design 113(3), 220–226", 1991),
    Reference("gosselin1990", "C. Gosselin, J. Angeles",
              "Singularity analysis of closed-loop kinematic chains",
              "IEEE Transactions on Robotics and Automation 6(3), 281–290", 1990),
    Reference("chablat1998", "D. Chablat, P. Wenger",
              "Working modes and aspects in fully parallel manipulators",
              "Proceedings of the IEEE International Conference on Robotics and Automation, Leuven, 1964–1969", 1998),
    Reference("golub1989", "G. H. Golub, C. F. Van Loan", "Matrix computations",
              "Johns Hopkins University Press, Baltimore, 2nd edition", 1989),
)


def reference(key: str) -> Reference:
    """The entry with this key.

    Raises
    ------
    KeyError   naming the key and the known keys.
    """
    for r in REFERENCES:
        if r.key == key:
            return r
    raise KeyError(f"no reference {key!r}; known: {', '.join(r.key for r in REFERENCES)}")
