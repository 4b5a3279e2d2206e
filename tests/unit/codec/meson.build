# SPDX-License-Identifier: LGPL-2.1-or-later
# Unit tests of the codec library (GoogleTest, no GStreamer).
foreach t : ['transforms', 'roundtrip', 'bitstream', 'kernels', 'slices', 'rtp_depacketizer', 'lossless']
  test('codec_' + t,
    executable('test_codec_' + t, 'test_codec_' + t + '.cpp', dependencies : [codec_dep, gtest_dep]),
    suite : 'unit', timeout : test_timeout)
endforeach

# The quality mapping against libjpeg's own quantizer (jpeg_set_quality).
jpeg_dep = dependency('libjpeg')
test('codec_quant_libjpeg',
  executable('test_quant_libjpeg', 'test_quant_libjpeg.cpp', dependencies : [codec_dep, gtest_dep, jpeg_dep]),
  suite : 'unit', timeout : test_timeout)
