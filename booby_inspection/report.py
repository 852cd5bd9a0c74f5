"""Readable text summaries of a MissionResult (used by ``run`` and ``mission``)."""

ROWS = (
    ('mean_detection_time', 'mean detection time', 's'),
    ('total_distance', 'total travelled distance', 'm'),
    ('max_tour_length', 'maximum tour length', 'm'),
    ('running_time', 'running time (planner)', 's'),
    ('avg_energy', 'average consumed energy', 'J'),
    ('makespan', 'makespan (last inspection)', 's'),
    ('wall_time', 'wall time (whole run)', 's'),
)


def metrics_table(result):
    """Format a fixed-width table of the five paper metrics, extras and bound ratios."""
    m = result.metrics()
    ratios = result.bound_ratios()
    bounds = result.bounds()
    lines = [f'{"metric":<30}{"value":>14}  unit  {"lower bound":>12}  ratio']
    for key, label, unit in ROWS:
        value = m[key]
        if key in bounds:
            extra = f'{bounds[key]:>12.1f}  {ratios[key]:5.2f}'
        else:
            extra = ''
        lines.append(f'{label:<30}{value:>14.3f}  {unit:<4}  {extra}')
    lines.append(f'{"defects found":<30}{m["defects_found"]:>14d}  of {m["defects_total"]}')
    lost = [f'{t.name} at {t.lost_at:.1f} s' for t in result.tours if t.lost_at is not None]
    if lost:
        lines.append(f'UAVs lost: {", ".join(lost)} (the survivors finished the mission)')
    lines.append(f'{"battery swaps":<30}{m["battery_swaps"]:>14d}')
    lines.append(f'{"final return to depot":<30}{m["return_distance"]:>14.1f}  m     '
                 '(not in the tour metrics)')
    lines.append(f'{"decisions":<30}{result.decisions:>14d}  '
                 f'({m["mean_decision_us"]:.1f} us each)')
    lines += separation_lines(result)
    return '\n'.join(lines)


def separation_lines(result):
    """Return the lines on the separation flown: closest approach, conflicts, pairs."""
    sep = result.separation
    if not sep:
        return []
    state = 'on' if sep.get('enabled', True) else 'OFF (flown as if alone)'
    closest = sep.get('closest_m')
    if closest is None or closest != closest:
        lines = [f'{"closest approach":<30}{"-":>14}  m     (never two UAVs in the air)']
    else:
        lines = [f'{"closest approach":<30}{closest:>14.3f}  m     '
                 f'({sep["closest_fraction"]:.2f} of the ellipsoid; separation {state})']
    lines.append(f'{"separation conflicts":<30}{int(sep.get("conflicts", 0)):>14d}')
    for pair in sep.get('pairs', [])[:10]:
        lines.append(f'  {pair["a"]} - {pair["b"]}: {pair["conflicts"]} conflict(s), closest '
                     f'{pair["closest_m"]:.3f} m ({pair["closest_fraction"]:.2f}) at '
                     f'{pair["time"]:.1f} s')
    if len(sep.get('pairs', [])) > 10:
        lines.append(f'  ... {len(sep["pairs"]) - 10} more pairs (result.json: separation)')
    return lines
