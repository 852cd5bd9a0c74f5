# Defect severity presets (paper Table 3): hotspots x defects per hotspot, hotspot radius.
# Units: radius in grid cells. Add custom presets here; names are used by `severity:`.
severities:
  simple: {hotspots: 3, defects_per_hotspot: 10, radius_cells: 30}
  average: {hotspots: 9, defects_per_hotspot: 20, radius_cells: 30}
  advanced: {hotspots: 27, defects_per_hotspot: 30, radius_cells: 30}
