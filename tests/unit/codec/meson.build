# Unit tests of the codec library (GoogleTest, no GStreamer).
foreach t : ['transforms', 'roundtrip', 'bitstream', 'kernels', 'slices']
  test('codec_' + t,
    executable('test_codec_' + t, 'test_codec_' + t + '.cpp', dependencies : [codec_dep, gtest_dep]),
    suite : 'unit', timeout : test_timeout)
endforeach
