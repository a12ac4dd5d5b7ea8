"""What each section of the paper report hands to the report: `Section`."""
from dataclasses import dataclass, field


@dataclass
class Section:
    """One part of the report.

    Attributes
    ----------
    title : str
    markdown : str
        Body; ``{{fig:NAME}}`` stands for the link to figure NAME.
    numbers : object or None
        The section's numbers (a dataclass of what was measured), for tests and for other sections;
        None when the section was skipped.
    figures : list of str
        File names written into the output folder.
    """

    title: str
    markdown: str
    numbers: object = None
    figures: list = field(default_factory=list)


def figure_link(name: str) -> str:
    """The placeholder a section's Markdown uses for figure `name` (the report turns it into a link)."""
    return "{{fig:" + name + "}}"
