"""Draw docs/rig/wiring.png: the paper's bench wired to the rig firmware (docs/rig/wiring.md).

    .venv/bin/python scripts/draw_wiring.py [--out docs/rig/wiring.png]

(a) the electrical wiring: Arduino Mega 2560, the two low-side valve drivers (logic-level MOSFET, flyback
diode, gate resistor and pull-down), the 12 V supply with the emergency-stop switch, the pressure transducers
and the load-cell amplifier with their input filters, grounds; (b) the hydraulic circuit with the sensors
and the relief valve in place. A drawing, no data: nothing random.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from matplotlib.patches import Rectangle

from hea_core.plotting import new_figure, save

ROOT = Path(__file__).resolve().parent.parent
LW = 1.3
SIG = "#1f4e9c"  # signal wires
PWR = "#b22222"  # +12 V
GND = "#222222"


def wire(ax, pts, color=GND, lw=LW):
    p = np.asarray(pts, float)
    ax.plot(p[:, 0], p[:, 1], color=color, lw=lw, solid_capstyle="round", zorder=2)


def dot(ax, x, y, color=GND):
    ax.plot([x], [y], "o", ms=3.5, color=color, zorder=4)


def box(ax, x, y, w, h, text, fc="#f4f4f4", fs=8, weight="normal"):
    ax.add_patch(Rectangle((x, y), w, h, fc=fc, ec="k", lw=LW, zorder=3))
    ax.text(x + w / 2, y + h / 2, text, ha="center", va="center", fontsize=fs, weight=weight, zorder=5)


def resistor(ax, x, y0, y1, label, color=GND, horizontal=False):
    """A zig-zag resistor between (x, y0) and (x, y1) (or (y0, x)-(y1, x) horizontally)."""
    n = 6
    t = np.linspace(0.25, 0.75, 2 * n + 1)
    s = np.r_[0, 0.25, t, 0.75, 1]
    off = np.r_[0, 0, [0.12 * (-1) ** i if 0 < i < 2 * n else 0 for i in range(2 * n + 1)], 0, 0]
    a = y0 + (y1 - y0) * s
    pts = np.c_[a, x + off] if horizontal else np.c_[x + off, a]
    wire(ax, pts, color)
    if horizontal:
        ax.text((y0 + y1) / 2, x + 0.22, label, ha="center", va="bottom", fontsize=7)
    else:
        ax.text(x + 0.2, (y0 + y1) / 2, label, ha="left", va="center", fontsize=7)


def capacitor(ax, x, y_top, y_bot, label):
    ym = (y_top + y_bot) / 2
    wire(ax, [(x, y_top), (x, ym + 0.06)])
    wire(ax, [(x, ym - 0.06), (x, y_bot)])
    wire(ax, [(x - 0.16, ym + 0.06), (x + 0.16, ym + 0.06)], lw=2)
    wire(ax, [(x - 0.16, ym - 0.06), (x + 0.16, ym - 0.06)], lw=2)
    ax.text(x + 0.22, ym, label, ha="left", va="center", fontsize=7)


def ground(ax, x, y):
    wire(ax, [(x, y), (x, y - 0.15)])
    for i, w in enumerate((0.22, 0.14, 0.06)):
        wire(ax, [(x - w, y - 0.15 - 0.07 * i), (x + w, y - 0.15 - 0.07 * i)])


def diode(ax, x, y_anode, y_cathode, label):
    """A diode drawn vertically, anode at the bottom, cathode (bar) at the top."""
    ym = (y_anode + y_cathode) / 2
    h = 0.18
    wire(ax, [(x, y_anode), (x, ym - h / 2)])
    wire(ax, [(x, ym + h / 2), (x, y_cathode)])
    tri = np.array([(x - 0.15, ym - h / 2), (x + 0.15, ym - h / 2), (x, ym + h / 2), (x - 0.15, ym - h / 2)])
    ax.fill(tri[:, 0], tri[:, 1], fc="white", ec="k", lw=LW, zorder=3)
    wire(ax, [(x - 0.15, ym + h / 2), (x + 0.15, ym + h / 2)], lw=2)
    ax.text(x + 0.22, ym, label, ha="left", va="center", fontsize=7)


def coil(ax, x, y_bot, y_top, label):
    wire(ax, [(x, y_top), (x, y_top - 0.12)], PWR)
    wire(ax, [(x, y_bot), (x, y_bot + 0.12)])
    t = np.linspace(0, 4 * np.pi, 200)
    yy = np.linspace(y_top - 0.12, y_bot + 0.12, 200)
    ax.plot(x - 0.12 * np.abs(np.sin(t)), yy, color="k", lw=LW, zorder=3)
    ax.text(x - 0.25, (y_top + y_bot) / 2, label, ha="right", va="center", fontsize=7)


def mosfet(ax, x, y, label):
    """N-channel MOSFET: drain up at (x, y + 0.45), source down at (x, y - 0.45), gate left at (x - 0.45, y)."""
    wire(ax, [(x, y + 0.45), (x, y + 0.22), (x - 0.15, y + 0.22)])
    wire(ax, [(x, y - 0.45), (x, y - 0.22), (x - 0.15, y - 0.22)])
    wire(ax, [(x - 0.15, y - 0.3), (x - 0.15, y + 0.3)], lw=2)
    wire(ax, [(x - 0.24, y - 0.22), (x - 0.24, y + 0.22)], lw=1.6)
    wire(ax, [(x - 0.45, y), (x - 0.24, y)], SIG)
    ax.annotate("", xy=(x - 0.15, y - 0.22), xytext=(x - 0.02, y - 0.22), arrowprops=dict(arrowstyle="-|>", lw=1))
    ax.text(x + 0.12, y, label, ha="left", va="center", fontsize=7)


def driver(ax, x, y_gnd, y_12v, name, route):
    """One low-side valve driver; ``route``: the gate wire's points from the board's pin to the resistor."""
    y_m = y_gnd + 1.0
    coil(ax, x, y_m + 0.55, y_12v, f"{name} valve\ncoil 12 V")
    diode(ax, x + 0.75, y_m + 0.55, y_12v, "flyback\n1N4007\n(UF4007)")
    wire(ax, [(x, y_m + 0.55), (x + 0.75, y_m + 0.55)])
    wire(ax, [(x, y_12v), (x + 0.75, y_12v)], PWR)
    dot(ax, x, y_12v, PWR)
    mosfet(ax, x, y_m, "logic-level\nN-MOSFET\n(IRLZ44N)")
    wire(ax, [(x, y_m - 0.45), (x, y_gnd)])
    dot(ax, x, y_gnd)
    # gate: series resistor from the pin, pull-down to the source's ground
    gx = x - 0.45
    resistor(ax, y_m, gx - 1.4, gx - 0.5, "100 Ω", SIG, horizontal=True)
    wire(ax, [(gx - 0.5, y_m), (gx, y_m)], SIG)
    wire(ax, [*route, (gx - 1.4, y_m)], SIG)
    dot(ax, gx - 0.25, y_m, SIG)
    resistor(ax, gx - 0.25, y_m, y_gnd + 0.05, "10 kΩ")
    wire(ax, [(gx - 0.25, y_gnd + 0.05), (gx - 0.25, y_gnd)])
    dot(ax, gx - 0.25, y_gnd)


def electrical(ax):
    ax.set_xlim(-0.2, 15.2)
    ax.set_ylim(-1.0, 10.4)
    # host and board
    box(ax, -0.1, 8.6, 1.6, 1.0, "host PC\n(hea rig)", fc="#e8eef8")
    box(ax, 0.6, 0.6, 2.3, 7.0, "Arduino\nMega 2560\n(ATmega2560,\n16 MHz, 5 V)\n\nfirmware/", fc="#e6f2e6", fs=8)
    wire(ax, [(0.7, 8.6), (0.7, 7.6)], SIG, lw=2.5)
    ax.text(0.8, 8.1, "USB (UART0,\n1 Mbaud)", fontsize=7, va="center")
    pins = {"D11": 7.0, "D22": 6.2, "D23": 5.4, "A0": 4.4, "A1": 3.2, "A2": 2.0, "5V": 1.2, "GND": 0.9}
    for name, y in pins.items():
        ax.text(2.85, y, name, ha="right", va="center", fontsize=7)
    # tick strobe to the logic analyser
    wire(ax, [(2.9, 7.0), (3.5, 7.0), (3.5, 7.4)], SIG)
    box(ax, 3.0, 7.4, 2.8, 0.8, "logic analyser (edge timing)\nch0 D11 tick, ch1 D22, ch2 D23", fc="#fff7e0", fs=7)
    # 12 V supply, e-stop, rail
    y12, yg = 9.6, 5.2
    box(ax, 12.9, 8.9, 2.1, 1.0, "12 V supply\n(valves; the pump\nhas its own switch)", fc="#fde8e8", fs=7)
    wire(ax, [(12.9, 9.6), (12.3, 9.6)], PWR)
    wire(ax, [(12.0, 9.6), (11.55, 9.85)], PWR, lw=1.8)  # e-stop contact
    wire(ax, [(12.3, 9.6), (12.0, 9.6)], PWR)
    wire(ax, [(11.5, 9.6), (6.4, 9.6)], PWR)
    ax.text(11.8, 9.95, "E-STOP (NC,\nlatching)", ha="center", va="bottom", fontsize=7, color=PWR)
    ax.text(6.4, 9.7, "+12 V (coils)", fontsize=7, color=PWR, va="bottom")
    capacitor(ax, 11.2, y12, 8.6, "470 µF\n25 V")
    dot(ax, 11.2, y12, PWR)
    # the drivers: D22 straight, D23 under the power ground rail to the LP driver
    driver(ax, 6.6, yg, y12, "HP", [(2.9, 6.2)])
    driver(ax, 9.8, yg, y12, "LP", [(2.9, 5.4), (3.7, 5.4), (3.7, 4.95), (7.7, 4.95), (7.7, 6.2)])
    wire(ax, [(5.9, yg), (12.4, yg)])
    ax.text(10.5, yg + 0.06, "power ground (coil return)", fontsize=7, va="bottom")
    # star ground: the coil return, the supply's minus and the board's GND meet at one point
    sx, sy = 12.4, yg
    dot(ax, sx, sy)
    ax.text(sx + 0.12, sy - 0.05, "star point", fontsize=7, weight="bold", va="top")
    wire(ax, [(sx, sy), (sx, 8.9)])
    wire(ax, [(11.2, 8.6), (sx, 8.6)])
    dot(ax, sx, 8.6)
    ax.text(sx + 0.08, 8.95, "−", fontsize=9)
    wire(ax, [(2.9, 0.9), (3.3, 0.9), (3.3, -0.3), (sx, -0.3), (sx, sy)])
    ax.text(
        6.0,
        -0.25,
        "signal ground: board GND, transducers, amplifier, filter capacitors (ground symbols), to the star point only",
        fontsize=7,
        va="bottom",
    )
    # sensors: RC filters (1 kOhm, 330 nF: 480 Hz) into A0-A2, boxes, +5 V feed
    sens = [
        (4.4, "supply pressure\n0-10 bar, 0.5-4.5 V"),
        (3.2, "actuator pressure\n0-10 bar, 0.5-4.5 V"),
        (2.0, "load-cell amplifier\n0-5 V = -10..+10 N"),
    ]
    for y, text in sens:
        resistor(ax, y, 2.9, 3.9, "1 kΩ", SIG, horizontal=True)
        wire(ax, [(3.9, y), (5.3, y)], SIG)
        dot(ax, 4.5, y, SIG)
        capacitor(ax, 4.5, y, y - 0.5, "330 nF")
        ground(ax, 4.5, y - 0.5)
        box(ax, 5.3, y - 0.35, 2.6, 0.7, text, fc="#eef6fb", fs=7)
        wire(ax, [(7.6, y - 0.35), (7.6, y - 0.5)])
        ground(ax, 7.6, y - 0.5)
        wire(ax, [(8.3, y + 0.2), (7.9, y + 0.2)], PWR, lw=1.0)
    box(ax, 8.9, 1.65, 1.6, 0.7, "load cell\n(bridge)", fc="#eef6fb", fs=7)
    for dy in (-0.24, -0.12, 0.0, 0.12):
        wire(ax, [(7.9, 2.0 + dy), (8.9, 2.0 + dy)], lw=0.8)
    # 5 V to the transducers and the amplifier (ratiometric with the ADC's reference, AVcc)
    wire(ax, [(2.9, 1.2), (3.1, 1.2), (3.1, 0.3), (8.3, 0.3), (8.3, 4.6)], PWR, lw=1.0)
    ax.text(8.45, 0.45, "+5 V from the board (ratiometric with the ADC reference)", fontsize=7, color=PWR)
    ax.text(
        0.0,
        -0.95,
        "Valve pins high = coil on. The 10 kΩ pull-downs keep both coils off while the board resets or runs its "
        "bootloader (pins floating).\nThe E-STOP cuts the coils' 12 V: HP closes; LP closes too (a normally-open "
        "LP valve vents the tube instead).",
        fontsize=7,
        color="0.25",
    )
    ax.set_title("(a) electrical wiring", loc="left", fontsize=10)


def hydraulic(ax):
    ax.set_xlim(-0.2, 15.2)
    ax.set_ylim(-0.3, 3.3)
    y = 1.6
    parts = [
        (0.0, "tank", "#eef6fb"),
        (1.8, "pump\n12 V, 36 W", "#f4f4f4"),
        (3.8, "accumulator +\npressure switch\n(~600 kPa)", "#f4f4f4"),
        (6.2, "HP valve\n(NC)", "#fde8e8"),
        (8.4, "actuator\n(tube)", "#e6f2e6"),
        (10.6, "LP valve\n(NC or NO)", "#e8eef8"),
        (12.8, "tank", "#eef6fb"),
    ]
    for x, text, fc in parts:
        box(ax, x, y - 0.45, 1.6, 0.9, text, fc=fc, fs=7)
    for a, b in zip(parts, parts[1:]):
        ax.annotate("", xy=(b[0], y), xytext=(a[0] + 1.6, y), arrowprops=dict(arrowstyle="-|>", lw=1.2))
    # transducers and the relief valve
    box(ax, 3.85, 2.5, 1.9, 0.5, "p supply → A0", fc="white", fs=7)
    wire(ax, [(4.8, 2.5), (4.8, y + 0.45)], lw=1)
    box(ax, 8.25, 2.5, 1.9, 0.5, "p actuator → A1", fc="white", fs=7)
    wire(ax, [(9.2, 2.5), (9.2, y + 0.45)], lw=1)
    box(ax, 8.2, 0.0, 2.0, 0.55, "relief valve (hardware),\nset above p_trip", fc="#fff0d0", fs=7)
    wire(ax, [(9.0, y - 0.45), (9.0, 0.55)], lw=1)
    wire(ax, [(10.2, 0.27), (13.6, 0.27), (13.6, y - 0.45)], lw=1)
    ax.text(11.0, 0.35, "to tank", fontsize=7)
    ax.set_title("(b) hydraulic circuit: where the sensors and the relief valve go", loc="left", fontsize=10)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "rig" / "wiring.png")
    out = ap.parse_args().out
    fig, (a, b) = new_figure(2, 1, size=(13.0, 10.5), gridspec_kw={"height_ratios": [3.2, 1.0]})
    for ax in (a, b):
        ax.set_aspect("equal")
        ax.axis("off")
    electrical(a)
    hydraulic(b)
    fig.tight_layout()
    save(fig, out, dpi=110)
    print(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
