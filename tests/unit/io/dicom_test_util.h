// SPDX-License-Identifier: LGPL-2.1-or-later
// Writes small synthetic DICOM slices with GDCM's own writer for the DICOM
// reader's tests: one element at a time, so a test can leave out or spoil any
// of them.
#pragma once

#include <gdcmDataSet.h>
#include <gdcmFile.h>
#include <gdcmWriter.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace dicomtest {

struct Slice {
  int columns = 16, rows = 16;
  int bits_allocated = 16, bits_stored = 16, pixel_representation = 1;  // int16
  int samples_per_pixel = 1;
  std::string photometric = "MONOCHROME2";
  std::vector<uint8_t> pixels;  // native little-endian samples
  std::string series_uid = "1.2.826.0.1.3680043.2.1125.1.1";
  std::string series_description = "synthetic";
  int series_number = 1;
  std::string sop_uid = "1.2.826.0.1.3680043.2.1125.2.1";
  int instance_number = 1;
  std::optional<std::vector<double>> position = std::vector<double>{0, 0, 0};
  std::optional<std::vector<double>> orientation = std::vector<double>{1, 0, 0, 0, 1, 0};
  std::optional<std::vector<double>> pixel_spacing = std::vector<double>{0.8, 0.7};  // row \ column
  std::optional<double> slice_thickness, slope, intercept;
  struct Extra {
    uint16_t group, element;
    gdcm::VR::VRType vr;
    std::string value;
  };
  std::vector<Extra> extra;  // more elements, any VR (a wrong one too)
};

template <typename T>
std::vector<uint8_t> samples(const std::vector<T> &v) {
  std::vector<uint8_t> out(v.size() * sizeof(T));
  std::memcpy(out.data(), v.data(), out.size());
  return out;
}

inline std::string ds_list(const std::vector<double> &v) {
  std::ostringstream s;
  s.precision(10);
  for (size_t i = 0; i < v.size(); ++i) s << (i ? "\\" : "") << v[i];
  return s.str();
}

inline void put_string(gdcm::DataSet &ds, uint16_t group, uint16_t element, gdcm::VR vr, std::string value) {
  if (value.size() % 2) value += vr == gdcm::VR::UI ? '\0' : ' ';
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(vr);
  de.SetByteValue(value.data(), gdcm::VL(uint32_t(value.size())));
  ds.Replace(de);
}

inline void put_us(gdcm::DataSet &ds, uint16_t group, uint16_t element, uint16_t value) {
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(gdcm::VR::US);
  de.SetByteValue(reinterpret_cast<const char *>(&value), gdcm::VL(2));
  ds.Replace(de);
}

// Explicit VR little endian, CT Image Storage.
inline void write_slice(const std::string &path, const Slice &s) {
  gdcm::Writer w;
  gdcm::File &file = w.GetFile();
  file.GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataSet &ds = file.GetDataSet();
  put_string(ds, 0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.2");
  put_string(ds, 0x0008, 0x0018, gdcm::VR::UI, s.sop_uid);
  put_string(ds, 0x0008, 0x0060, gdcm::VR::CS, "CT");
  put_string(ds, 0x0008, 0x103e, gdcm::VR::LO, s.series_description);
  put_string(ds, 0x0020, 0x000d, gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.3.1");
  put_string(ds, 0x0020, 0x000e, gdcm::VR::UI, s.series_uid);
  put_string(ds, 0x0020, 0x0011, gdcm::VR::IS, std::to_string(s.series_number));
  put_string(ds, 0x0020, 0x0013, gdcm::VR::IS, std::to_string(s.instance_number));
  if (s.position) put_string(ds, 0x0020, 0x0032, gdcm::VR::DS, ds_list(*s.position));
  if (s.orientation) put_string(ds, 0x0020, 0x0037, gdcm::VR::DS, ds_list(*s.orientation));
  if (s.slice_thickness) put_string(ds, 0x0018, 0x0050, gdcm::VR::DS, ds_list({*s.slice_thickness}));
  put_us(ds, 0x0028, 0x0002, uint16_t(s.samples_per_pixel));
  put_string(ds, 0x0028, 0x0004, gdcm::VR::CS, s.photometric);
  put_us(ds, 0x0028, 0x0010, uint16_t(s.rows));
  put_us(ds, 0x0028, 0x0011, uint16_t(s.columns));
  if (s.pixel_spacing) put_string(ds, 0x0028, 0x0030, gdcm::VR::DS, ds_list(*s.pixel_spacing));
  put_us(ds, 0x0028, 0x0100, uint16_t(s.bits_allocated));
  put_us(ds, 0x0028, 0x0101, uint16_t(s.bits_stored));
  put_us(ds, 0x0028, 0x0102, uint16_t(s.bits_stored - 1));
  put_us(ds, 0x0028, 0x0103, uint16_t(s.pixel_representation));
  if (s.intercept) put_string(ds, 0x0028, 0x1052, gdcm::VR::DS, ds_list({*s.intercept}));
  if (s.slope) put_string(ds, 0x0028, 0x1053, gdcm::VR::DS, ds_list({*s.slope}));
  for (const Slice::Extra &e : s.extra) put_string(ds, e.group, e.element, e.vr, e.value);
  gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
  pixels.SetVR(s.bits_allocated > 8 ? gdcm::VR::OW : gdcm::VR::OB);
  std::vector<uint8_t> bytes = s.pixels;
  if (bytes.size() % 2) bytes.push_back(0);
  pixels.SetByteValue(reinterpret_cast<const char *>(bytes.data()), gdcm::VL(uint32_t(bytes.size())));
  ds.Replace(pixels);
  w.SetFileName(path.c_str());
  if (!w.Write()) throw std::runtime_error("GDCM cannot write " + path);
}

}  // namespace dicomtest
