"""The walls of a CAVE unfolded about its front wall, for pictures of all its screens at once: side
walls turn out to the front wall's left and right, the floor folds down below it, the ceiling up
above it, a back wall goes beside the right wall. The live status page draws the same layout."""


def _sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def unfolded(screens):
    """screens: [{name, size, bottom_left, bottom_right, top_left}] (room metres) ->
    [{name, size, bl, br, tl}] in 2D metres, y up."""
    front = min(min(s["bottom_left"][2], s["bottom_right"][2], s["top_left"][2]) for s in screens)
    placed = []
    for s in screens:
        n = _cross(_sub(s["bottom_right"], s["bottom_left"]), _sub(s["top_left"], s["bottom_left"]))
        ax, ay, az = (abs(v) for v in n)
        back = az >= ax and az >= ay and n[2] < 0

        def flat(p):
            x, y, z = p
            d = z - front
            if az >= ax and az >= ay:
                return [-x, y] if back else [x, y]
            if ax >= ay:
                return [x - d, y] if n[0] > 0 else [x + d, y]
            return [x, y - d] if n[1] > 0 else [x, y + d]

        placed.append({"name": s["name"], "size": s["size"], "bl": flat(s["bottom_left"]), "br": flat(s["bottom_right"]),
                       "tl": flat(s["top_left"]), "back": back})
    corners = lambda p: [p["bl"], p["br"], p["tl"], [p["br"][0] + p["tl"][0] - p["bl"][0], p["br"][1] + p["tl"][1] - p["bl"][1]]]
    others = [c for p in placed if not p["back"] for c in corners(p)]
    right = max(c[0] for c in others) if others else 0
    for p in placed:
        if p["back"]:
            shift = right + 0.2 - min(c[0] for c in corners(p))
            for k in ("bl", "br", "tl"):
                p[k][0] += shift
    return placed
