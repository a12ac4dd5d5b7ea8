"""The drawing's ``<style>`` sheets applied inline, once, as svgelements would apply them.

svgelements joins the text of every matching rule into each element's style
and parses it again there, with patterns that take quadratic time on some
text; here each rule is parsed once, in linear time, and every element gets
the properties svgelements would have given it (`apply_stylesheets`).
"""
from typing import Optional

from lxml import etree


def _strip_css_comments(text):
    """``re.sub(svgelements.REGEX_CSS_COMMENT, "", text)`` in linear time (the pattern is quadratic on an
    unclosed ``/*``): ``/* ... */``, and ``//`` to the end of its line."""
    out, i, n = [], 0, len(text)
    unclosed = False  # no '*/' after some '/*': every later '/*' is no comment either
    while True:
        j = text.find("/", i)
        if j < 0 or j + 1 >= n:
            out.append(text[i:])
            return "".join(out)
        after = text[j + 1]
        if after == "*" and not unclosed:
            end = text.find("*/", j + 2)
            if end >= 0:
                out.append(text[i:j])
                i = end + 2
                continue
            unclosed = True
        if after == "/":
            end = text.find("\n", j + 2)
            out.append(text[i:j])
            i = n if end < 0 else end
            continue
        out.append(text[i:j + 1])
        i = j + 1


def _css_rules(text):
    """``re.findall(svgelements.REGEX_CSS_STYLE, text)`` in linear time (the pattern is quadratic on text
    without braces): (selectors, declarations) pairs, as ``SELECTORS { DECLARATIONS }`` matches."""
    rules, p, n = [], 0, len(text)
    while p < n:
        q = text.find("{", p)
        if q < 0:
            break
        if q == p:
            p += 1
            continue
        r = text.find("}", q + 1)
        if r < 0:
            break
        if r == q + 1:
            p = q + 1
            continue
        body = text[q + 1:r]
        lead = len(body) - len(body.lstrip())
        rules.append((text[p:q], body[min(lead, len(body) - 1):]))
        p = r + 1
    return rules


def _declaration(item, names):
    """What one ';'-separated style item sets, as svgelements reads it: ``KEY:VALUE`` (exactly one ':')."""
    parts = item.split(":")
    if len(parts) == 2:
        key = parts[0].strip()
        if key in names:
            return {key: parts[1].strip()}
    return {}


class _Rules:
    """One selector's declarations, as svgelements keeps them: the text of its rules joined by ';'.

    The text may be as long as the sheet, so it is kept as what matters of
    it: its ';'-separated items' count, the first and last items verbatim
    (svgelements runs the ``*`` rules' last item into the tag rules' first),
    and what the items between set (`middle`, the last of each property wins).
    """

    __slots__ = ("count", "first", "middle", "last")

    def __init__(self, count, first, middle, last):
        self.count, self.first, self.middle, self.last = count, first, middle, last

    @classmethod
    def of(cls, text, names):
        items = text.split(";")
        middle = {}
        for item in items[1:-1]:
            middle.update(_declaration(item, names))
        return cls(len(items), items[0], middle, items[-1])

    def every(self, names):
        """What all the items set."""
        if self.count == 1:
            return _declaration(self.first, names)
        return {**_declaration(self.first, names), **self.middle, **_declaration(self.last, names)}

    def but_last(self, names):
        return {} if self.count == 1 else {**_declaration(self.first, names), **self.middle}

    def but_first(self, names):
        return {} if self.count == 1 else {**self.middle, **_declaration(self.last, names)}

    def then(self, other, names):
        """This text with `other` appended as svgelements appends a rule: a ';' between, unless it ends with one."""
        if self.count >= 2 and self.last == "":
            return _Rules(self.count - 1 + other.count, self.first, {**self.middle, **other.but_last(names)}, other.last)
        return _Rules(self.count + other.count, self.first, {**self.but_first(names), **other.but_last(names)},
                      other.last)

    def run_into(self, other, names):
        """What this text followed directly by `other` sets (svgelements' ``*`` rules, then the tag's)."""
        return {**self.but_last(names), **_declaration(self.last + other.first, names), **other.but_first(names)}


def apply_stylesheets(doc: etree._Element, names: frozenset[str]) -> None:
    """Give every element of svgelements' copy its stylesheet properties inline, then empty the sheets.

    svgelements joins the text of every rule that matches an element into its
    style and parses that text again for each element: a long sheet times many
    elements takes hours, and its patterns take quadratic time on some text.
    Here each rule is parsed once (`_css_rules`), and each element gets, as
    its inline style, the properties svgelements would have given it (among
    `names`, the ones it reads): the rules of the sheets before it in the
    document, in svgelements' order (``*``, its tag, ``#id``, then for each
    class ``.class`` and ``tag.class``, then its own style), the last of each
    property winning; nothing for an element under ``display:none`` (nor for
    the sheets there). The class attributes go too.
    """
    rules = {}
    joined = {}  # (the * rules, a tag's rules) -> what they set run together
    hidden = set()  # elements svgelements does not look into (display:none)
    display = {None: None}
    for event, element in etree.iterwalk(doc, events=("start", "end")):
        if not isinstance(element.tag, str):
            continue
        parent = element.getparent()
        if event == "end":
            if element not in hidden and svgelements_tag(element) == "style":
                text = _strip_css_comments(element.text or "").strip()
                for selectors, body in _css_rules(text):
                    parsed = _Rules.of(body.strip(), names)
                    for selector in selectors.strip().split(","):
                        selector = selector.strip()
                        rules[selector] = rules[selector].then(parsed, names) if selector in rules else parsed
            continue
        if parent in hidden:
            hidden.add(element)
            continue
        if rules:
            tag = svgelements_tag(element)
            star, own = rules.get("*"), rules.get(tag)
            if star is not None and own is not None:
                if (star, own) not in joined:
                    joined[(star, own)] = star.run_into(own, names)
                css = dict(joined[(star, own)])
            elif star is not None or own is not None:
                css = (star if star is not None else own).every(names)
            else:
                css = {}
            matched = [rules.get("#" + element.get("id"))] if element.get("id") is not None else []
            for name in (element.get("class") or "").split(" ") if element.get("class") is not None else ():
                matched += [rules.get("." + name), rules.get(f"{tag}.{name}")]
            for selected in matched:
                if selected is not None:
                    css.update(selected.every(names))
            if css:
                inline = element.get("style")
                text = ";".join(f"{key}:{value}" for key, value in css.items())
                element.set("style", text + (";" + inline if inline else "") if inline is not None else text)
        if element.get("class") is not None:
            del element.attrib["class"]
        own_display = declarations_of(element.get("style"), names).get("display", element.get("display"))
        display[element] = own_display if own_display is not None else display.get(parent)
        if display[element] is not None and display[element].lower() == "none":
            hidden.add(element)
    for element in doc.iter():
        if isinstance(element.tag, str) and svgelements_tag(element) == "style":
            element.text = None


def declarations_of(style: Optional[str], names: frozenset[str]) -> dict[str, str]:
    out = {}
    for item in (style or "").split(";"):
        out.update(_declaration(item, names))
    return out


def svgelements_tag(element: etree._Element) -> str:
    """An element's tag as svgelements names it (it cuts 28 characters off what starts like the SVG namespace)."""
    tag = element.tag
    return tag[28:] if tag.startswith("{http://www.w3.org/2000/svg") else tag
