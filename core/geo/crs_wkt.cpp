#include "core/geo/crs_wkt.hpp"

#include <cstdio>

namespace artslam {

namespace {

constexpr const char* kGeogcs =
    "GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563,AUTHORITY[\"EPSG\",\"7030\"]],"
    "AUTHORITY[\"EPSG\",\"6326\"]],PRIMEM[\"Greenwich\",0,AUTHORITY[\"EPSG\",\"8901\"]],"
    "UNIT[\"degree\",0.0174532925199433,AUTHORITY[\"EPSG\",\"9122\"]],AUTHORITY[\"EPSG\",\"4326\"]]";

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

}  // namespace

std::string crs_wkt(const Crs& crs, const GeoPoint& origin) {
  switch (crs.kind) {
    case CrsKind::kUtm:
      return "PROJCS[\"" + crs.name + "\"," + kGeogcs + ",PROJECTION[\"Transverse_Mercator\"]," +
             "PARAMETER[\"latitude_of_origin\",0],PARAMETER[\"central_meridian\"," + number(6.0 * crs.zone - 183.0) +
             "],PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\",500000],PARAMETER[\"false_northing\"," +
             (crs.northp ? "0" : "10000000") + "],UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],AXIS[\"Easting\",EAST]," +
             "AXIS[\"Northing\",NORTH],AUTHORITY[\"EPSG\",\"" + std::to_string(crs.epsg) + "\"]]";
    case CrsKind::kEcef:
      return "GEOCCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563,AUTHORITY[\"EPSG\",\"7030\"]],"
             "AUTHORITY[\"EPSG\",\"6326\"]],PRIMEM[\"Greenwich\",0,AUTHORITY[\"EPSG\",\"8901\"]],"
             "UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],AXIS[\"Geocentric X\",OTHER],AXIS[\"Geocentric Y\",OTHER],"
             "AXIS[\"Geocentric Z\",NORTH],AUTHORITY[\"EPSG\",\"4978\"]]";
    case CrsKind::kEnu: break;
  }
  const std::string at = number(origin.latitude) + ", " + number(origin.longitude) + ", " + number(origin.altitude);
  return "COMPD_CS[\"local ENU at " + at + " (WGS 84)\",PROJCS[\"local ENU at " + at + "\"," + kGeogcs +
         ",PROJECTION[\"Orthographic\"],PARAMETER[\"latitude_of_origin\"," + number(origin.latitude) +
         "],PARAMETER[\"central_meridian\"," + number(origin.longitude) +
         "],PARAMETER[\"false_easting\",0],PARAMETER[\"false_northing\",0],UNIT[\"metre\",1],AXIS[\"Easting\",EAST],"
         "AXIS[\"Northing\",NORTH]],VERT_CS[\"height above the tangent plane at " + at +
         "\",VERT_DATUM[\"local tangent plane at the map origin\",2000],UNIT[\"metre\",1],AXIS[\"Up\",UP]]]";
}

}  // namespace artslam
