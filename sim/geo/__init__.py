"""Geography: the one geodesy and the geographic inputs, the lowest layer of the harness.

- `sim.geo.geodesy`: WGS84 <-> local ENU at a geodetic origin (PROJ, with the exact formulas
  written out as its check, and `LocalFrame`, their scalar form for the flight loop);
- `sim.geo.geoinput`: fields and obstacles given in WGS84 (GeoJSON, KML) to ENU polygons;
- `sim.geo.geotiff`: terrain from a GeoTIFF elevation model (the only importer of rasterio).
"""
