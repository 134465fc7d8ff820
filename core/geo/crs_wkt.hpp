#pragma once
#include <string>

#include "core/geo/crs.hpp"

namespace artslam {

// The CRS as OGC WKT (WKT1, the form LAS 1.4's OGC coordinate system VLR and GDAL/PDAL read): UTM and ECEF with
// their EPSG codes. The local ENU frame of a map (a tangent plane at its origin, which WKT1 has no word for) as a
// compound frame named with the origin: an orthographic projection centred on the origin for east and north
// (what a GIS needs to place it: the two agree to millimetres within a kilometre) and, for up, the height above
// the tangent plane at the origin (below the ellipsoidal height by about d²/2R, 8 cm at 1 km). UTM and ECEF
// heights are ellipsoidal (Crs).
std::string crs_wkt(const Crs& crs, const GeoPoint& origin);

}  // namespace artslam
