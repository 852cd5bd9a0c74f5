#!/usr/bin/env python3
"""
Draw the architecture of booby_inspection from its code: packages, imports, processes, topics.

Left: every subpackage and top-level module of the package as a box (modules, lines),
stacked so that a box sits above every box it imports (its rank: how many others it
reaches through imports), an arrow per importing pair labelled with the number of
modules that import (function-local imports included); an arrow that points up or
sideways closes an import circle and is drawn red. Right: the topics between the
processes, one row each, from the topic table of the recorder (recording/topics.py,
built on ros_protocol's names) and every create_publisher / create_subscription call in
the nodes: a filled dot where a process publishes the topic, a ring where it subscribes.
A process is a module with a ``main`` (nodes/, crazyflie_standin/) and every module of
its package it imports; ``{uav}`` stands for each UAV's name.

Usage: ``python scripts/architecture.py [--out docs/img/architecture.png]`` (ROS-free:
reads the source with ``ast`` and imports only ros_protocol and recording.topics).
"""

import argparse
import ast
from collections import defaultdict
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGE = 'booby_inspection'
UAV = '{uav}'       # stands for every UAV's name in a topic


def modules():
    """Return {dotted module name: parsed ast} of every module of the package."""
    out = {}
    base = os.path.join(ROOT, PACKAGE)
    for folder, _, files in os.walk(base):
        for name in sorted(files):
            if name.endswith('.py'):
                path = os.path.join(folder, name)
                rel = os.path.relpath(path, ROOT)[:-3].replace(os.sep, '.')
                rel = rel[:-len('.__init__')] if rel.endswith('.__init__') else rel
                with open(path, encoding='utf-8') as f:
                    text = f.read()
                out[rel] = (ast.parse(text, path), text.count('\n'))
    return out


def imported(module, tree, known):
    """Return the package modules that ``module`` imports anywhere (function-local too)."""
    package = module if module in known and is_package(module, known) else \
        module.rsplit('.', 1)[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split('.')
                base = '.'.join(parts[:len(parts) - node.level + 1])
                base = f'{base}.{node.module}' if node.module else base
            else:
                base = node.module or ''
            names = [base] + [f'{base}.{a.name}' for a in node.names]
        else:
            continue
        for name in names:
            while name and name not in known:
                name = name.rpartition('.')[0]
            if name and name != module and name != PACKAGE:
                out.add(name)
    return out


def is_package(module, known):
    """Whether ``module`` has sub-modules among ``known``."""
    return any(k.startswith(module + '.') for k in known)


def group(module):
    """Return the box of a module: its subpackage, or itself at the top level."""
    parts = module.split('.')
    return parts[1] if len(parts) > 1 else parts[0]


def imports_ros(tree):
    """Whether a module imports rclpy or a ROS message package anywhere."""
    for node in ast.walk(tree):
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
            [node.module or ''] if isinstance(node, ast.ImportFrom) and not node.level else []
        if any(n.split('.')[0] == 'rclpy' or n.split('.')[0].endswith(('_msgs', '_interfaces'))
               for n in names):
            return True
    return False


def package_graph(mods):
    """Return ({box: (modules, lines, imports ROS)}, {(box, imported box): importers})."""
    sizes = defaultdict(lambda: [0, 0, False])
    edges = defaultdict(set)
    for module, (tree, lines) in mods.items():
        if module == PACKAGE:
            continue
        box = group(module)
        sizes[box][0] += 1
        sizes[box][1] += lines
        sizes[box][2] |= imports_ros(tree)
        for other in imported(module, tree, mods):
            if group(other) != box:
                edges[(box, group(other))].add(module)
    return dict(sizes), {k: len(v) for k, v in edges.items()}


def ranks(boxes, edges):
    """Return {box: how many other boxes it reaches through imports}."""
    out = {}
    for box in boxes:
        seen, todo = set(), [box]
        while todo:
            here = todo.pop()
            for (a, b) in edges:
                if a == here and b not in seen and b != box:
                    seen.add(b)
                    todo.append(b)
        out[box] = len(seen)
    return out


def topic_of(node, rp):
    """Return the topic an ast expression names (``{uav}`` for a UAV's name), or None."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value if node.value.startswith('/') else None
    if isinstance(node, ast.Attribute) and node.attr.startswith('TOPIC_'):
        return getattr(rp, node.attr, None)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
            and node.func.attr.endswith('_topic'):
        return getattr(rp, node.func.attr)(UAV)
    if isinstance(node, ast.JoinedStr):
        text = ''
        for part in node.values:
            if isinstance(part, ast.Constant):
                text += part.value
            elif isinstance(part.value, ast.Attribute) and part.value.attr == 'NS':
                text += rp.NS
            else:
                text += UAV
        return text if text.startswith('/') else None
    return None


def endpoints(tree, rp):
    """Return {(topic, 'pub' | 'sub')} of every create_publisher/subscription call in a module."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) \
                and node.func.attr in ('create_publisher', 'create_subscription') \
                and len(node.args) >= 2:
            topic = topic_of(node.args[1], rp)
            if topic:
                out.add((topic, 'pub' if node.func.attr == 'create_publisher' else 'sub'))
    return out


def process_topics(mods):
    """Return ({process: {(topic, 'pub' | 'sub')}}, the topics in table order)."""
    sys.path.insert(0, ROOT)
    from booby_inspection import ros_protocol as rp
    from booby_inspection.recording import topics as mt
    table = list(mt.mission_topics([UAV]))
    mains = [m for m, (tree, _) in mods.items()
             if group(m) in ('nodes', 'crazyflie_standin')
             and any(isinstance(n, ast.FunctionDef) and n.name == 'main' for n in tree.body)]
    out = {}
    for main in mains:
        ends = set()
        for module in reachable(main, mods):
            ends |= endpoints(mods[module][0], rp)
        if main.endswith('recorder'):     # it subscribes to the table's topics, by name
            ends |= {(topic, 'sub') for topic in table}
        if ends:
            out[executables().get(main, main.rsplit('.', 1)[1])] = ends
    extra = sorted({t for ends in out.values() for t, _ in ends} - set(table))
    return out, table + extra


def executables():
    """Return {module: executable name} from setup.py's CONSOLE_SCRIPTS."""
    with open(os.path.join(ROOT, 'setup.py'), encoding='utf-8') as f:
        tree = ast.parse(f.read())
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and getattr(node.targets[0], 'id', '') == \
                'CONSOLE_SCRIPTS':
            for item in ast.literal_eval(node.value):
                name, target = (part.strip() for part in item.split('='))
                out[target.split(':')[0]] = name
    return out


def reachable(main, mods):
    """Return ``main`` and every module of its own package it imports, transitively."""
    box = group(main)
    reach, todo = {main}, [main]
    while todo:
        here = todo.pop()
        for other in imported(here, mods[here][0], mods):
            if group(other) == box and other not in reach:
                reach.add(other)
                todo.append(other)
    return reach


def draw_packages(ax, sizes, edges):
    """Draw the package boxes and their imports on ``ax``."""
    rank = ranks(sizes, edges)
    layers = defaultdict(list)
    for box in sorted(sizes, key=lambda b: (-sizes[b][1], b)):
        layers[rank[box]].append(box)
    order = sorted(layers)
    pos = {}
    for y, level in enumerate(order):
        row = layers[level]
        for x, box in enumerate(row):
            pos[box] = ((x + 0.5) / len(row), y / max(1, len(order) - 1))
    for (a, b), count in sorted(edges.items()):
        (xa, ya), (xb, yb) = pos[a], pos[b]
        circle = ya <= yb
        ax.annotate('', xy=(xb, yb + 0.035), xytext=(xa, ya - 0.035),
                    arrowprops={'arrowstyle': '-|>', 'lw': 0.8 + 0.25 * min(count, 8),
                                'color': 'tab:red' if circle else '0.55',
                                'shrinkA': 14, 'shrinkB': 14,
                                'connectionstyle': 'arc3,rad=%.2f' % (0.35 if circle else 0.06)})
        t = 0.42 if circle else 0.55
        ax.text(xa + t * (xb - xa), ya + t * (yb - ya) - 0.01, str(count), fontsize=7,
                color='tab:red' if circle else '0.3', ha='center', va='center',
                bbox={'boxstyle': 'round,pad=0.1', 'fc': 'white', 'ec': 'none', 'alpha': 0.8})
    for box, (n, lines, ros) in sizes.items():
        x, y = pos[box]
        ax.text(x, y, f'{box}\n{n} module{"s" if n > 1 else ""}, {lines:,} lines',
                ha='center', va='center', fontsize=10,
                bbox={'boxstyle': 'round,pad=0.4', 'ec': '0.3',
                      'fc': '#dbe9f6' if ros else '#d9f0d3'})
    ax.text(0.5, -0.08, 'blue: imports rclpy or ROS messages somewhere; green: ROS-free',
            ha='center', fontsize=9, transform=ax.transAxes)
    ax.set_xlim(-0.05, 1.05)
    ax.set_ylim(-0.1, 1.1)
    ax.axis('off')
    ax.set_title(f'{PACKAGE}: packages and their imports (arrow: imports; number: importing '
                 'modules;\nred: an import circle) - a box sits above what it imports',
                 fontsize=10)


def draw_topics(ax, ends, topics):
    """Draw the topic x process table (publisher dot, subscriber ring) on ``ax``."""
    procs = sorted(ends, key=lambda p: (-len(ends[p]), p))
    used = [t for t in topics if any((t, k) in ends[p] for p in procs for k in ('pub', 'sub'))]
    for row, topic in enumerate(used):
        y = len(used) - 1 - row
        xs = [x for x, p in enumerate(procs) if (topic, 'pub') in ends[p]
              or (topic, 'sub') in ends[p]]
        if row % 2 == 0:
            ax.axhspan(y - 0.5, y + 0.5, color='0.95', zorder=0)
        if xs:
            ax.plot([min(xs), max(xs)], [y, y], color='0.6', lw=1, zorder=1)
        for x, proc in enumerate(procs):
            if (topic, 'pub') in ends[proc]:
                ax.plot(x, y, 'o', ms=8, color='tab:blue', zorder=3)
            elif (topic, 'sub') in ends[proc]:
                ax.plot(x, y, 'o', ms=8, mfc='white', mec='tab:orange', mew=2, zorder=3)
    ax.set_yticks(range(len(used)))
    ax.set_yticklabels(list(reversed(used)), fontsize=9, family='monospace')
    ax.set_xticks(range(len(procs)))
    ax.set_xticklabels(procs, fontsize=10, rotation=35, ha='left')
    ax.xaxis.tick_top()
    ax.set_xlim(-0.5, len(procs) - 0.5)
    ax.set_ylim(-0.5, len(used) - 0.5)
    for side in ('right', 'bottom'):
        ax.spines[side].set_visible(False)
    ax.plot([], [], 'o', color='tab:blue', label='publishes')
    ax.plot([], [], 'o', mfc='white', mec='tab:orange', mew=2, label='subscribes')
    ax.legend(loc='upper center', bbox_to_anchor=(0.5, -0.01), ncol=2, fontsize=8,
              frameon=False)
    ax.set_title('processes and the topics between them', fontsize=10, pad=40)


def main(argv=None):
    """Write the picture (blocks a few seconds)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', default=os.path.join(ROOT, 'docs', 'img', 'architecture.png'))
    args = parser.parse_args(argv)
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    mods = modules()
    sizes, edges = package_graph(mods)
    ends, topics = process_topics(mods)
    fig, (left, right) = plt.subplots(1, 2, figsize=(17, 10),
                                      gridspec_kw={'width_ratios': [1.25, 1]})
    draw_packages(left, sizes, edges)
    draw_topics(right, ends, topics)
    fig.tight_layout()
    fig.subplots_adjust(right=0.93)
    fig.savefig(args.out, dpi=100)
    print(f'wrote {args.out}: {len(sizes)} packages, {len(edges)} import arrows, '
          f'{len(ends)} processes, {len(topics)} topics')
    return 0


if __name__ == '__main__':
    sys.exit(main())
