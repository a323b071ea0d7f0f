#include "dicom_writer.h"

#include <gdcmDataElement.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>
#include <gdcmWriter.h>
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

namespace bc::test {

namespace fs = std::filesystem;

// The stored value of point (x, y) of slice k: distinct, within 12 bits.
std::uint16_t stored(const SliceWrite& w, std::int64_t x, std::int64_t y, std::int64_t k) {
  return std::uint16_t((k * w.rows + y) * w.columns + x) * 13 % 4096;
}

// The slice's data set written tag by tag (gdcm::Writer fills the file meta from it): the
// reader under test sees exactly these values, none derived by GDCM's image helpers.
void write_slice(const fs::path& path, const SliceWrite& w, int k, double z) {
  gdcm::Writer writer;
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  const auto text = [&](std::uint16_t group, std::uint16_t element, const gdcm::VR& vr, std::string value) {
    if (value.size() % 2) value += vr == gdcm::VR::UI ? '\0' : ' ';  // DICOM values have even length
    gdcm::DataElement e(gdcm::Tag(group, element));
    e.SetVR(vr);
    e.SetByteValue(value.data(), std::uint32_t(value.size()));
    ds.Replace(e);
  };
  const auto us = [&](std::uint16_t element, std::uint16_t value) {
    gdcm::DataElement e(gdcm::Tag(0x0028, element));
    e.SetVR(gdcm::VR::US);
    e.SetByteValue(reinterpret_cast<const char*>(&value), 2);
    ds.Replace(e);
  };
  const auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  text(0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.2");  // CT Image Storage
  text(0x0008, 0x0018, gdcm::VR::UI, w.series + "." + std::to_string(k + 1));
  text(0x0008, 0x0060, gdcm::VR::CS, "CT");
  text(0x0020, 0x000d, gdcm::VR::UI, "1.2.826.0.1.3680043.2.1125.9");
  text(0x0020, 0x000e, gdcm::VR::UI, w.series);
  text(0x0020, 0x0013, gdcm::VR::IS, std::to_string(k + 1));
  text(0x0020, 0x0032, gdcm::VR::DS, "-10\\20\\" + num(z));
  text(0x0020, 0x0037, gdcm::VR::DS, "1\\0\\0\\0\\1\\0");
  us(0x0002, 1);
  text(0x0028, 0x0004, gdcm::VR::CS, "MONOCHROME2");
  us(0x0010, w.rows);
  us(0x0011, w.columns);
  text(0x0028, 0x0030, gdcm::VR::DS, num(w.row_spacing) + "\\" + num(w.column_spacing));
  us(0x0100, 16);
  us(0x0101, w.bits_stored);
  us(0x0102, std::uint16_t(w.bits_stored - 1));
  us(0x0103, w.is_signed ? 1 : 0);
  text(0x0028, 0x1052, gdcm::VR::DS, num(w.intercept));
  text(0x0028, 0x1053, gdcm::VR::DS, num(w.slope));
  std::vector<std::uint16_t> pixels;
  for (std::int64_t y = 0; y < w.rows; ++y)
    for (std::int64_t x = 0; x < (w.pixel_columns < 0 ? w.columns : w.pixel_columns); ++x)
      pixels.push_back(stored(w, x, y, k));
  gdcm::DataElement data(gdcm::Tag(0x7fe0, 0x0010));
  data.SetVR(gdcm::VR::OW);
  data.SetByteValue(reinterpret_cast<const char*>(pixels.data()), std::uint32_t(pixels.size() * 2));
  ds.Replace(data);
  writer.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write()) << path;
}

// Slices k = 0 .. n-1 at z = 100 + 2.5 k, written under names that do not sort by position.
void write_series(const fs::path& dir, const SliceWrite& w, int n, int skip) {
  fs::create_directories(dir);
  for (int k = 0; k < n; ++k)
    if (k != skip)
      write_slice(dir / ("IM" + std::to_string((k * 7) % n) + "_" + std::to_string(k * 31 % 97)), w, k, 100 + 2.5 * k);
}

void write_dicomdir(const fs::path& path, const std::vector<std::string>& references) {
  const auto cs = [](std::uint16_t element, std::string value) {
    if (value.size() % 2) value += ' ';
    gdcm::DataElement e(gdcm::Tag(0x0004, element));
    e.SetVR(gdcm::VR::CS);
    e.SetByteValue(value.data(), std::uint32_t(value.size()));
    return e;
  };
  gdcm::SmartPointer<gdcm::SequenceOfItems> records = new gdcm::SequenceOfItems;
  records->SetLengthToUndefined();
  const auto add = [&](const std::string& type, const std::string& reference) {
    gdcm::Item item;
    item.SetVLToUndefined();
    item.GetNestedDataSet().Insert(cs(0x1430, type));
    if (!reference.empty()) item.GetNestedDataSet().Insert(cs(0x1500, reference));
    records->AddItem(item);
  };
  add("PATIENT", "");
  add("STUDY", "");
  add("SERIES", "");
  for (const std::string& r : references) add("IMAGE", r);
  gdcm::DataElement sequence(gdcm::Tag(0x0004, 0x1220));
  sequence.SetVR(gdcm::VR::SQ);
  sequence.SetValue(*records);
  sequence.SetVLToUndefined();
  gdcm::Trace::WarningOff();  // a DICOMDIR has no SOPClassUID in its data set, only in its meta
  gdcm::Writer writer;
  writer.GetFile().GetDataSet().Insert(sequence);
  gdcm::FileMetaInformation& meta = writer.GetFile().GetHeader();
  meta.SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  const auto uid = [&](std::uint16_t element, std::string value) {
    if (value.size() % 2) value += '\0';
    gdcm::DataElement e(gdcm::Tag(0x0002, element));
    e.SetVR(gdcm::VR::UI);
    e.SetByteValue(value.data(), std::uint32_t(value.size()));
    meta.Insert(e);
  };
  uid(0x0002, gdcm::MediaStorage::GetMSString(gdcm::MediaStorage::MediaStorageDirectoryStorage));
  uid(0x0003, "1.2.826.0.1.3680043.2.1125.7");
  writer.SetFileName(path.c_str());
  ASSERT_TRUE(writer.Write()) << path;
}

}  // namespace bc::test
