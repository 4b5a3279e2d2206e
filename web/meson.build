# SPDX-License-Identifier: LGPL-2.1-or-later
# The browser viewer (docs/design/web-viewer.md): the page (this folder) and
# codec/'s decoder compiled to WebAssembly, balance_decoder.wasm.
#
# The WebAssembly build is a separate clang invocation per source for
# --target=wasm32-wasi against Debian's wasi-libc and wasm32 libc++ (no meson
# cross file: the native build stays as it is).  LZ4 comes from the C sources
# of Debian's lz4 source package, which tools/deps.sh unpacks into
# subprojects/lz4-debian.  Without the toolchain or those sources the module is
# left out with a message, and the tests that need it are not registered.
web_files = files('index.html', 'viewer.css', 'viewer.js', 'decoder.js', 'frame_request.js', 'request_loop.js',
                  'camera.js', 'session.js', 'stats.js', 'package.json')
web_install_dir = get_option('datadir') / 'gst-balance' / 'web'

wasm_decoder = disabler()
wasm_clangxx = find_program('clang++', required : false)
wasm_clang = find_program('clang', required : false)
lz4_src_dir = meson.project_source_root() / 'subprojects' / 'lz4-debian' / 'lib'
wasm_why = ''
if get_option('fuzzing')
  wasm_why = 'not in a fuzzing build'
elif not wasm_clangxx.found() or not wasm_clang.found()
  wasm_why = 'clang not found'
elif not import('fs').exists(lz4_src_dir / 'lz4.c')
  wasm_why = 'no LZ4 sources in subprojects/lz4-debian (tools/deps.sh unpacks them)'
else
  # Can this clang compile and link C++ for wasm32-wasi (wasi-libc, libc++,
  # the wasm32 compiler-rt)?  A throw and a thread_local need cxx_runtime.cpp.
  probe = run_command(wasm_clangxx, '--target=wasm32-wasi', '-mexec-model=reactor', '-std=c++17', '-O1',
    '-o', meson.current_build_dir() / 'wasm-probe.wasm',
    meson.current_source_dir() / 'wasm' / 'probe.cpp', meson.current_source_dir() / 'wasm' / 'cxx_runtime.cpp',
    '-I', meson.project_source_root(), check : false)
  if probe.returncode() != 0
    wasm_why = 'clang cannot link for wasm32-wasi (wasi-libc, libc++-dev-wasm32, libc++abi-14-dev-wasm32, ' + \
      'libclang-rt-dev-wasm32): ' + probe.stderr().strip().split('\n')[0]
  endif
endif

if wasm_why == ''
  # The same floats as the native build: IEEE single precision, no contraction
  # into fused multiply-adds (WebAssembly has none; said explicitly anyway),
  # and the plain C++ kernels (simd_dispatch.h: no SSE2 or AVX2 here).
  wasm_flags = ['--target=wasm32-wasi', '-O3', '-mmutable-globals', '-ffp-contract=off', '-DNDEBUG']
  wasm_cxx_gen = generator(wasm_clangxx, output : '@BASENAME@.o', depfile : '@BASENAME@.o.d',
    arguments : wasm_flags + ['-std=c++17', '-I', meson.project_source_root(), '-I', lz4_src_dir,
                              '-MD', '-MF', '@DEPFILE@', '-c', '@INPUT@', '-o', '@OUTPUT@'])
  wasm_c_gen = generator(wasm_clang, output : '@BASENAME@.o', depfile : '@BASENAME@.o.d',
    arguments : wasm_flags + ['-std=c99', '-MD', '-MF', '@DEPFILE@', '-c', '@INPUT@', '-o', '@OUTPUT@'])
  # Exactly what balance::Decoder needs (codec/decoder.cpp's includes and theirs).
  wasm_codec_sources = files(
    '../codec/block_levels.cpp',
    '../codec/coefficient_coding.cpp',
    '../codec/color.cpp',
    '../codec/decoder.cpp',
    '../codec/fast_dct.cpp',
    '../codec/frame_header.cpp',
    '../codec/lossless_residual.cpp',
    '../codec/quant_tables.cpp',
    '../codec/reconstruct.cpp',
    '../codec/simd_dispatch.cpp',
  )
  wasm_objects = [
    wasm_cxx_gen.process(wasm_codec_sources, 'wasm/decoder_api.cpp', 'wasm/cxx_runtime.cpp'),
    wasm_c_gen.process(lz4_src_dir / 'lz4.c'),
  ]
  # A reactor (no main): the page calls the exports.  The shadow stack pointer
  # is exported so that decoder.js can restore it after a trap (cxx_runtime.cpp).
  wasm_decoder = custom_target('balance_decoder.wasm', input : wasm_objects, output : 'balance_decoder.wasm',
    command : [wasm_clangxx, '--target=wasm32-wasi', '-mexec-model=reactor', '-O3',
               '-Wl,--export=__stack_pointer', '-Wl,--strip-all', '@INPUT@', '-o', '@OUTPUT@'],
    build_by_default : true, install : true, install_dir : web_install_dir)
  message('web: building balance_decoder.wasm')
else
  message('web: balance_decoder.wasm left out: ' + wasm_why)
endif
install_data(web_files, install_dir : web_install_dir)

# The tests (tests/web): native helpers that write what codec/ and control/
# make of a stream and of requests, and node scripts that compare the page's
# modules with them.
if get_option('tests').allowed() and not get_option('fuzzing')
  web_tests_dir = meson.project_source_root() / 'tests' / 'web'
  web_codec_fixture = executable('web-codec-fixture', '../tests/web/codec_fixture.cpp',
    dependencies : [codec_dep])
  web_request_fixture = executable('web-frame-request-fixture', '../tests/web/frame_request_fixture.cpp',
    dependencies : [frame_request_dep])
  # For tests/web/web_bench.mjs (a bench, not a test): MS-SSIM of two raw images.
  executable('web-ms-ssim', '../tests/web/ms_ssim_fixture.cpp', dependencies : [metrics_dep])
  node = find_program('node', required : false)
  if not node.found()
    message('web: node not found: the web tests are left out')
  else
    test('web_page_logic', node, args : ['--test', web_tests_dir / 'page_logic_test.mjs'],
      suite : 'web', timeout : 60)
    test('web_frame_request', node, args : [web_tests_dir / 'frame_request_test.mjs', web_request_fixture],
      suite : 'web', timeout : 60)
    if wasm_why == ''
      test('web_wasm_decoder', node,
        args : [web_tests_dir / 'wasm_decoder_test.mjs', web_codec_fixture, wasm_decoder, meson.current_build_dir()],
        suite : 'web', timeout : 60)
      # Once per browser (tests/web/browsers.mjs); exit 77 (skipped)
      # without that browser or puppeteer-core.
      foreach browser : [['web_browser', 'chromium'], ['web_browser_firefox', 'firefox']]
        test(browser[0], node,
          args : [web_tests_dir / 'browser_test.mjs', web_codec_fixture, wasm_decoder, meson.current_build_dir()],
          env : {'BALANCE_BROWSER' : browser[1]}, suite : 'web', timeout : 120)
      endforeach
    endif
  endif
endif
