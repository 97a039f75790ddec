"""XML as the front ends read it: the standard library's expat with every DTD refused (so no
entity expansion and no external entity can be declared), into a tree of elements that know their
line; nothing else is opened."""

from __future__ import annotations

import xml.parsers.expat
from dataclasses import dataclass, field

from ..errors import SpecError
from .checks import printable


@dataclass
class Element:
    """An XML element: its tag, attributes, line in the file and child elements."""

    tag: str
    attributes: dict[str, str]
    line: int
    children: list[Element] = field(default_factory=list)

    def find(self, tag: str) -> Element | None:
        """The first child with ``tag``, or None."""
        return next((child for child in self.children if child.tag == tag), None)


def read_xml(raw: bytes, source: str, root: str, what: str) -> Element:
    """The root element of the XML ``raw`` (read from ``source``), which must be ``<root>``;
    ``what`` names the format in messages (``a URDF``).  A DOCTYPE, malformed XML or an unknown
    encoding is a ``SpecError`` naming the line."""
    parser = xml.parsers.expat.ParserCreate()
    stack: list[Element] = []
    roots: list[Element] = []

    def start(tag: str, attributes: dict[str, str]) -> None:
        element = Element(tag, attributes, parser.CurrentLineNumber)
        (stack[-1].children if stack else roots).append(element)
        stack.append(element)

    def refuse_dtd(*_) -> None:
        raise SpecError(f"{source}, line {parser.CurrentLineNumber}: a DOCTYPE (DTD, entities) is not accepted in {what}")

    parser.StartElementHandler = start
    parser.EndElementHandler = lambda tag: stack.pop()
    parser.StartDoctypeDeclHandler = refuse_dtd
    parser.EntityDeclHandler = refuse_dtd
    parser.ExternalEntityRefHandler = refuse_dtd
    try:
        parser.Parse(raw, True)
    except xml.parsers.expat.ExpatError as error:
        message = xml.parsers.expat.ErrorString(error.code)
        raise SpecError(f"{source}, line {error.lineno}: malformed XML: {message}") from None
    except (LookupError, ValueError) as error:  # an encoding the declaration names but Python lacks
        raise SpecError(f"{source}: cannot read the XML ({printable(str(error))})") from None
    if not roots or roots[0].tag != root:
        raise SpecError(f"{source}: expected a <{root}> root element, got "
                        f"{'<' + roots[0].tag + '>' if roots else 'no element'}")
    return roots[0]
