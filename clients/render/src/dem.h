// Geodetic DEM tile: a lat/lon grid of heights above a body's ellipsoid.
//
// File format (text, '#' starts a comment, tokens separated by whitespace):
//   fovea-dem 1
//   body mars|earth|moon            (or: ellipsoid <a_m> <flattening>)
//   origin <lat_deg> <lon_deg>      south-west sample
//   spacing <dlat_deg> <dlon_deg>   both > 0
//   size <rows> <cols>              2..4097 each
//   <rows*cols heights in metres>   row 0 southernmost, each row west to east
// Anything else (missing keys, bad numbers, |h| > 100 km, too few or too many
// heights) is rejected with "FILE:LINE: what".
#pragma once

#include <string>
#include <vector>

namespace fovea::render {

struct Ellipsoid {
    std::string name;
    double a_m = 0;       // equatorial radius
    double flattening = 0;
};

// IAU 2000 Mars (3396.19 km / 3376.20 km), WGS84, IAU Moon sphere.
Ellipsoid body_ellipsoid(const std::string& body); // throws on unknown body

struct Dem {
    Ellipsoid body;
    double lat0_deg = 0, lon0_deg = 0, dlat_deg = 0, dlon_deg = 0;
    int rows = 0, cols = 0;
    std::vector<float> height_m; // rows*cols, row-major from the south

    float at(int r, int c) const { return height_m[static_cast<size_t>(r) * cols + c]; }
    double lat(int r) const { return lat0_deg + r * dlat_deg; }
    double lon(int c) const { return lon0_deg + c * dlon_deg; }
};

Dem parse_dem(const std::string& text, const std::string& name);
Dem load_dem(const std::string& path);
std::string format_dem(const Dem& dem); // writes the format above

// Synthetic Mars tile (deterministic): 513x513 samples, ~10 m spacing near
// the Pathfinder site in Ares Vallis (19.1 N, 326.8 E), fractal relief with
// craters. `size` must be 32*k+1.
Dem synthetic_mars_tile(int size = 513);

} // namespace fovea::render
