#include "render/vti.h"

#include <sstream>

#include <vtkCellData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataWriter.h>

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
  vtkNew<vtkImageData> image;
  image->SetExtent(0, X, 0, Y, 0, Z);  // points: one more than cells along each axis
  image->SetOrigin(g.min_m.x(), g.min_m.y(), g.min_m.z());
  image->SetSpacing(g.voxel_m, g.voxel_m, g.voxel_m);
  for (const auto& l : layers) {
    vtkNew<vtkUnsignedCharArray> a;
    a->SetName(l.name.c_str());
    a->SetNumberOfValues(vtkIdType(n));
    // VTK: x fastest, then y, then z.
    vtkIdType o = 0;
    for (int k = 0; k < Z; ++k)
      for (int j = 0; j < Y; ++j)
        for (int i = 0; i < X; ++i) a->SetValue(o++, (*l.values)[g.flat(i, j, k)]);
    image->GetCellData()->AddArray(a);
  }
  image->GetCellData()->SetActiveScalars(layers[0].name.c_str());
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();  // raw bytes, not base64
  writer->SetCompressorTypeToNone();
  writer->SetHeaderTypeToUInt64();
  writer->SetByteOrderToLittleEndian();
  writer->WriteToOutputStringOn();
  if (!writer->Write()) throw std::runtime_error("vti: vtkXMLImageDataWriter failed");
  std::ostringstream head;
  head << "<?xml version=\"1.0\"?>\n";
  if (classes) {
    head << "<!-- hocc occupancy grid, ego frame (x forward, y left, z up), metres. class set '" << classes->name
         << "': free " << int(classes->free_id) << ", ignore " << int(classes->ignore_id) << ";";
    for (const auto& c : classes->classes) head << " " << int(c.id) << "=" << c.name;
    head << " -->\n";
  }
  return head.str() + writer->GetOutputString();
}

void write_vti(const std::filesystem::path& path, const GridSpec& grid, const std::vector<VtiLayer>& layers,
               const ClassSet* classes) {
  write_file_atomically(path, vti_bytes(grid, layers, classes));
}

}  // namespace hocc::render
