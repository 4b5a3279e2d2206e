# libFuzzer target for the decoder's bitstream parser; only with -Dfuzzing=true
# and clang (libclang-rt-14-dev).  `meson test --suite fuzz` seeds a corpus and
# fuzzes for a bounded time.
if get_option('fuzzing')
  if meson.get_compiler('cpp').get_id() != 'clang'
    error('-Dfuzzing=true needs clang: CXX=clang++ meson setup ...')
  endif
  fuzz_args = ['-fsanitize=fuzzer,address,undefined', '-fno-sanitize-recover=undefined']
  fuzz_codec = static_library('balancecodec_fuzz', codec_sources,
    include_directories : top_inc, dependencies : [eigen_dep, lz4_dep],
    cpp_args : ['-fsanitize=fuzzer-no-link,address,undefined'], override_options : ['b_lundef=false'])
  fuzz_decoder = executable('fuzz_decoder', 'fuzz_decoder.cpp',
    include_directories : top_inc, dependencies : [lz4_dep], link_with : fuzz_codec,
    cpp_args : fuzz_args, link_args : fuzz_args, override_options : ['b_lundef=false'])
  make_corpus = executable('make_corpus', 'make_corpus.cpp', dependencies : [codec_dep])
  corpus_dir = meson.current_build_dir() / 'corpus'
  test('fuzz_decoder', find_program('sh'),
    args : ['-c', 'mkdir -p "$1" && "$2" "$1" && "$3" -max_total_time=30 -timeout=10 -rss_limit_mb=2048 -dict="$4" "$1"',
            'fuzz', corpus_dir, make_corpus.full_path(), fuzz_decoder.full_path(),
            meson.current_source_dir() / 'balance.dict'],
    depends : [fuzz_decoder, make_corpus], suite : 'fuzz', timeout : 180)
endif
