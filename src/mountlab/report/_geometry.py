"""3-D views in mm: the body's inertia ellipsoid, the mounts with their local axes, the TRA and the
principal elastic axes, and the figure and data of the animated mode shapes.

The inertia ellipsoid is the uniform solid ellipsoid with the body's mass and principal moments: with
principal moments I₁, I₂, I₃ its semi-axes are a₁² = 5 (I₂ + I₃ − I₁) / (2 m) (and cyclically), along the
principal inertia axes. A tensor that violates the triangle inequality (no solid has it) gets a zero
semi-axis there rather than an imaginary one.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["AXIS_COLOURS", "ellipsoid_semi_axes", "mode_animation", "system_view"]

FloatArray = NDArray[np.float64]

# u, v, w of each mount (red, green, blue as in most CAD tools), and the other lines.
AXIS_COLOURS: tuple[str, str, str] = ("#d62728", "#2ca02c", "#1f77b4")
TRA_COLOUR = "#ff7f0e"
ELASTIC_COLOUR = "#9467bd"
BODY_COLOUR = "#8fa8c8"
ELLIPSOID_STEPS = (24, 12)  # longitude, latitude facets of the ellipsoid mesh


def ellipsoid_semi_axes(mass: float, inertia: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Semi-axes [m] (shape (3,)) and axes (columns, shape (3, 3)) of the inertia ellipsoid."""
    moments, axes = np.linalg.eigh(np.asarray(inertia, dtype=float))
    total = float(np.sum(moments))
    squares = 5.0 * (total - 2.0 * moments) / (2.0 * mass)
    return np.sqrt(np.clip(squares, 0.0, None)), axes


def _ellipsoid_mesh(mass: float, inertia: FloatArray) -> tuple[FloatArray, NDArray[np.int_]]:
    """Vertices [mm], shape (n, 3), and triangles, shape (t, 3), of the inertia ellipsoid at the CG."""
    semi, axes = ellipsoid_semi_axes(mass, inertia)
    n_lon, n_lat = ELLIPSOID_STEPS
    theta = np.linspace(0.0, np.pi, n_lat + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, n_lon, endpoint=False)
    ring = np.stack(
        [
            np.outer(np.sin(theta), np.cos(phi)),
            np.outer(np.sin(theta), np.sin(phi)),
            np.outer(np.cos(theta), 1 + 0 * phi),
        ],
        axis=-1,
    ).reshape(-1, 3)
    unit = np.vstack([[0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0]])
    vertices = 1e3 * (unit * semi) @ axes.T
    faces: list[tuple[int, int, int]] = []
    top, bottom = 0, unit.shape[0] - 1

    def idx(i: int, j: int) -> int:
        return 1 + i * n_lon + j % n_lon

    for j in range(n_lon):
        faces.append((top, idx(0, j), idx(0, j + 1)))
        faces.append((bottom, idx(n_lat - 2, j + 1), idx(n_lat - 2, j)))
        for i in range(n_lat - 2):
            faces.append((idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)))
            faces.append((idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)))
    return vertices, np.array(faces, dtype=int)


def _size_mm(system: Any) -> float:
    """A length [mm] for axis arrows: a quarter of the mounting's extent (at least 50 mm)."""
    spread = [np.linalg.norm(m.position) for m in system.mounts]
    return max(250.0 * float(max(spread, default=0.2)), 50.0)


def _segments(starts: FloatArray, ends: FloatArray) -> dict[str, list[float | None]]:
    x: list[float | None] = []
    y: list[float | None] = []
    z: list[float | None] = []
    for a, b in zip(starts, ends, strict=True):
        x += [float(a[0]), float(b[0]), None]
        y += [float(a[1]), float(b[1]), None]
        z += [float(a[2]), float(b[2]), None]
    return {"x": x, "y": y, "z": z}


def _mount_axes(system: Any, length: float) -> list[dict[str, list[float | None]]]:
    """One segment set per local axis (u, v, w) for all mounts [mm]."""
    out = []
    for a in range(3):
        starts = np.array([1e3 * m.position for m in system.mounts])
        ends = starts + length * np.array([m.rotation[:, a] for m in system.mounts])
        out.append(_segments(starts, ends))
    return out


def _scene(title: str) -> dict[str, Any]:
    axis = {"title": {"font": {"size": 16}}, "tickfont": {"size": 13}}
    return {
        "xaxis": {**axis, "title": {"text": "x [mm]"}},
        "yaxis": {**axis, "title": {"text": "y [mm]"}},
        "zaxis": {**axis, "title": {"text": "z [mm]"}},
        "aspectmode": "data",
        "camera": {"eye": {"x": 1.5, "y": -1.6, "z": 0.9}},
    }


def _ellipsoid_trace(body: Any, colour: str, opacity: float, name: str, at_cg: bool = False) -> Any:
    """A body's inertia ellipsoid [mm] as a plotly mesh, about the origin (the first body's CG) or, with
    ``at_cg``, about the body's CG in the system's frame."""
    import plotly.graph_objects as go

    vertices, faces = _ellipsoid_mesh(body.mass, body.inertia)
    if at_cg:
        vertices = vertices + 1e3 * np.asarray(body.cg)
    return go.Mesh3d(
        x=vertices[:, 0],
        y=vertices[:, 1],
        z=vertices[:, 2],
        i=faces[:, 0],
        j=faces[:, 1],
        k=faces[:, 2],
        color=colour,
        opacity=opacity,
        name=name,
        showlegend=True,
        flatshading=True,
        hoverinfo="name",
    )


def _body_traces(system: Any, opacity: float) -> list[Any]:
    import plotly.graph_objects as go

    mounts = np.array([1e3 * m.position for m in system.mounts])
    traces: list[Any] = [
        _ellipsoid_trace(system.body, BODY_COLOUR, opacity, "inertia ellipsoid"),
        go.Scatter3d(
            x=mounts[:, 0],
            y=mounts[:, 1],
            z=mounts[:, 2],
            mode="markers+text",
            name="mounts",
            text=[m.name for m in system.mounts],
            textfont={"size": 16},
            textposition="top center",
            marker={"size": 7, "color": "#222", "symbol": "square"},
        ),
    ]
    for a, seg in enumerate(_mount_axes(system, 0.6 * _size_mm(system))):
        traces.append(
            go.Scatter3d(
                **seg, mode="lines", name=f"local {'uvw'[a]}", line={"color": AXIS_COLOURS[a], "width": 6}
            )
        )
    return traces


OTHER_BODY_COLOUR = "#9aa5b1"  # the bodies after the first, in the system view


def _other_bodies(system: Any) -> list[Any]:
    """The bodies after the first: each one's inertia ellipsoid at its CG, a torque rod as a line between
    its ends (mm, in the frame of the first body's CG)."""
    import plotly.graph_objects as go

    rods = {rod.name: rod for rod in system.torque_rods}
    traces: list[Any] = []
    for body in system.other_bodies:
        if body.name in rods:
            ends = 1e3 * np.asarray(rods[body.name].ends)
            traces.append(
                go.Scatter3d(
                    x=ends[:, 0],
                    y=ends[:, 1],
                    z=ends[:, 2],
                    mode="lines",
                    name=f"torque rod {body.name}",
                    line={"color": "#555", "width": 10},
                )
            )
            continue
        traces.append(
            _ellipsoid_trace(body, OTHER_BODY_COLOUR, 0.3, f"{body.name} inertia ellipsoid", at_cg=True)
        )
    return traces


def system_view(system: Any, coupling: Any) -> Any:
    """The body (every body for several), the mounts with local axes, the TRA and the elastic axes of the
    first body (plotly Figure, mm); ``coupling`` is a one-body CouplingReport or None."""
    import plotly.graph_objects as go

    fig = go.Figure(_body_traces(system, 0.35))
    for trace in _other_bodies(system):
        fig.add_trace(trace)
    length = 2.0 * _size_mm(system)
    fig.add_trace(
        go.Scatter3d(
            x=[0.0],
            y=[0.0],
            z=[0.0],
            mode="markers+text",
            text=["CG"],
            name="CG",
            marker={"size": 6, "color": "#000"},
            textfont={"size": 15},
        )
    )
    if coupling is not None:
        d = np.asarray(coupling.tra.direction)
        fig.add_trace(
            go.Scatter3d(
                **_segments(np.array([-length * d]), np.array([length * d])),
                mode="lines",
                name="torque roll axis",
                line={"color": TRA_COLOUR, "width": 8},
            )
        )
        centre = coupling.elastic_centre
        p = 1e3 * np.asarray(centre.position)
        axes = np.asarray(centre.principal_axes)
        fig.add_trace(
            go.Scatter3d(
                x=[p[0]],
                y=[p[1]],
                z=[p[2]],
                mode="markers+text",
                text=["EC"],
                name="elastic centre",
                marker={"size": 6, "color": ELASTIC_COLOUR, "symbol": "diamond"},
                textfont={"size": 15},
            )
        )
        half = 0.8 * length
        fig.add_trace(
            go.Scatter3d(
                **_segments(p - half * axes.T, p + half * axes.T),
                mode="lines",
                name="principal elastic axes",
                line={"color": ELASTIC_COLOUR, "width": 5, "dash": "dash"},
            )
        )
    fig.update_layout(
        scene=_scene("system"),
        margin={"l": 0, "r": 0, "t": 30, "b": 0},
        legend={"font": {"size": 15}},
        font={"size": 15},
    )
    return fig


def mode_animation(system: Any, result: Any, div_id: str) -> tuple[Any, dict[str, Any]]:
    """The figure of the animated mode shapes and the data its page script moves.

    Returns the plotly Figure (the undeformed body as a ghost, then the moving body, mounts and mount
    axes) and a JSON-compatible dict: the div id, the indices of the moving traces, their body-fixed
    points [mm] (relative to the CG) and, per mode, its label and the real and imaginary parts of its
    body shape (x, y, z [m], rx, ry, rz [rad], largest component 1).
    """
    import plotly.graph_objects as go

    ghost_vertices, faces = _ellipsoid_mesh(system.body.mass, system.body.inertia)
    fig = go.Figure(
        go.Mesh3d(
            x=ghost_vertices[:, 0],
            y=ghost_vertices[:, 1],
            z=ghost_vertices[:, 2],
            i=faces[:, 0],
            j=faces[:, 1],
            k=faces[:, 2],
            color="#bbbbbb",
            opacity=0.15,
            name="at rest",
            hoverinfo="skip",
            showlegend=True,
        )
    )
    moving = _body_traces(system, 0.75)
    for trace in moving:
        fig.add_trace(trace)
    bases = []
    for trace in moving:
        bases.append({key: [None if v is None else round(float(v), 3) for v in trace[key]] for key in "xyz"})
    shapes = np.asarray(result.mode_shapes)
    modes = []
    for r, f in enumerate(result.natural_frequencies_hz):
        kind = result.kinds[r] if hasattr(result, "kinds") else "body"
        modes.append(
            {
                "label": f"mode {r + 1}: {f:.3f} Hz, ζ {100 * result.damping_ratios[r]:.2f} %, {kind}, "
                f"dominant {result.dominant[r]}",
                "re": [float(v) for v in np.real(shapes[:, r])],
                "im": [float(v) for v in np.imag(shapes[:, r])],
            }
        )
    span = 1e3 * max(float(np.max(np.abs([m.position for m in system.mounts]))), 0.1) * 1.25
    scene = _scene("modes")
    for key in ("xaxis", "yaxis", "zaxis"):
        scene[key]["range"] = [-span, span]
    scene["aspectmode"] = "cube"
    fig.update_layout(
        scene=scene,
        margin={"l": 0, "r": 0, "t": 30, "b": 0},
        font={"size": 15},
        legend={"font": {"size": 15}},
        uirevision="keep",
    )
    data = {"div": div_id, "traces": list(range(1, 1 + len(moving))), "bases": bases, "modes": modes}
    return fig, data
