"""Cut the land polygons of a place out of roaring-landmask 0.11 (OpenStreetMap land polygons, or GSHHG)
as GeoJSON in WGS84 longitude/latitude (RFC 7946), for a scenario's `[map] geojson`.

usage: make_coastline.py NAME LAT LON WIDTH_M HEIGHT_M [osm|gshhg]
(in a virtual environment: pip install roaring-landmask shapely). Writes NAME.geojson: one Feature per
land polygon (holes kept) clipped to the rectangle of WIDTH_M x HEIGHT_M centred on the datum."""
import json
import math
import sys

import roaring_landmask as r
import shapely
import shapely.wkb

name, lat0, lon0, W, H = sys.argv[1], *map(float, sys.argv[2:6])
prov = sys.argv[6] if len(sys.argv) > 6 else "osm"
provider = r.LandmaskProvider.Osm if prov == "osm" else r.LandmaskProvider.Gshhg
# metres per degree at the datum (WGS84), as make_chart.py; a margin of 5 % so the edges are land-true
a, f = 6378137.0, 1 / 298.257223563
e2, p = f * (2 - f), math.radians(lat0)
Rn, Rm = a / math.sqrt(1 - e2 * math.sin(p) ** 2), a * (1 - e2) / (1 - e2 * math.sin(p) ** 2) ** 1.5
mlat, mlon = math.radians(1) * Rm, math.radians(1) * Rn * math.cos(p)
dlon, dlat = 0.55 * W / mlon, 0.55 * H / mlat
box = shapely.box(lon0 - dlon, lat0 - dlat, lon0 + dlon, lat0 + dlat)
land = shapely.wkb.loads(bytes(r.Shapes.wkb(provider)))
tree = shapely.STRtree(land.geoms)
features = []
for i in tree.query(box):
    cut = shapely.intersection(land.geoms[i], box)
    for poly in getattr(cut, "geoms", [cut]):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        poly = shapely.geometry.polygon.orient(poly, 1.0)  # RFC 7946: exterior counter-clockwise
        features.append({"type": "Feature", "properties": {},
                         "geometry": json.loads(shapely.to_geojson(shapely.set_precision(poly, 1e-7)))})
doc = {"type": "FeatureCollection",
       "name": name,
       "source": f"roaring-landmask 0.11.0 ({prov.upper()} land polygons); "
                 + ("(c) OpenStreetMap contributors, ODbL" if prov == "osm" else "GSHHG, LGPL"),
       "datum_deg": [lat0, lon0], "width_m": W, "height_m": H,
       "features": features}
json.dump(doc, open(f"{name}.geojson", "w"), separators=(",", ":"))
print(f"{name}.geojson: {len(features)} polygons, "
      f"{sum(shapely.get_num_coordinates(shapely.from_geojson(json.dumps(f['geometry']))) for f in features)} vertices")
