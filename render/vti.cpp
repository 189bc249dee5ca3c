#include "render/vti.h"

#include <cstring>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace hocc::render {

std::string vti_bytes(const GridSpec& g, const std::vector<VtiLayer>& layers, const ClassSet* classes) {
  if (layers.empty()) throw InputError("vti: nothing to write");
  const int X = g.dims.x(), Y = g.dims.y(), Z = g.dims.z();
  const size_t n = g.num_voxels();
  for (const auto& l : layers)
    if (!l.values || l.values->size() != n)
      throw InputError("vti: layer '" + l.name + "' has " + std::to_string(l.values ? l.values->size() : 0) +
                       " values, the grid " + g.describe() + " has " + std::to_string(n));
  std::ostringstream xml;
  xml.precision(10);
  xml << "<?xml version=\"1.0\"?>\n";
  if (classes) {
    xml << "<!-- hocc occupancy grid, ego frame (x forward, y left, z up), metres. class set '" << classes->name
        << "': free " << int(classes->free_id) << ", ignore " << int(classes->ignore_id) << ";";
    for (const auto& c : classes->classes) xml << " " << int(c.id) << "=" << c.name;
    xml << " -->\n";
  }
  xml << "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "  <ImageData WholeExtent=\"0 " << X << " 0 " << Y << " 0 " << Z << "\" Origin=\"" << g.min_m.x() << " "
      << g.min_m.y() << " " << g.min_m.z() << "\" Spacing=\"" << g.voxel_m << " " << g.voxel_m << " " << g.voxel_m
      << "\" Direction=\"1 0 0 0 1 0 0 0 1\">\n"
      << "    <Piece Extent=\"0 " << X << " 0 " << Y << " 0 " << Z << "\">\n"
      << "      <CellData Scalars=\"" << layers[0].name << "\">\n";
  uint64_t offset = 0;
  for (const auto& l : layers) {
    xml << "        <DataArray type=\"UInt8\" Name=\"" << l.name << "\" format=\"appended\" offset=\"" << offset
        << "\"/>\n";
    offset += 8 + n;
  }
  xml << "      </CellData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
  std::string out = xml.str();
  out.reserve(out.size() + layers.size() * (8 + n) + 40);
  std::vector<uint8_t> buf(n);
  for (const auto& l : layers) {
    const uint64_t size = n;  // little-endian on every platform hocc supports
    out.append(reinterpret_cast<const char*>(&size), 8);
    // VTK: x fastest, then y, then z.
    size_t o = 0;
    for (int k = 0; k < Z; ++k)
      for (int j = 0; j < Y; ++j)
        for (int i = 0; i < X; ++i) buf[o++] = (*l.values)[g.flat(i, j, k)];
    out.append(reinterpret_cast<const char*>(buf.data()), n);
  }
  out += "\n  </AppendedData>\n</VTKFile>\n";
  return out;
}

void write_vti(const std::filesystem::path& path, const GridSpec& grid, const std::vector<VtiLayer>& layers,
               const ClassSet* classes) {
  write_file_atomically(path, vti_bytes(grid, layers, classes));
}

}  // namespace hocc::render
