# SPDX-License-Identifier: LGPL-2.1-or-later
# libFuzzer targets for every parser of outside bytes; only with -Dfuzzing=true
# and clang (libclang-rt-14-dev).  docs/dev/reliability.md lists them with their
# figures.  `meson test --suite fuzz` fuzzes each for a bounded time, starting
# from its committed corpus (fuzz/corpus/NAME: the named seeds, and the
# hash-named inputs of the 1 M-run campaigns, minimized with -merge=1; the
# decoder also starts from what make_corpus writes, the error model from the
# shipped model file) and its dictionary (fuzz/NAME.dict).
if get_option('fuzzing')
  if meson.get_compiler('cpp').get_id() != 'clang'
    error('-Dfuzzing=true needs clang: CXX=clang++ meson setup ...')
  endif
  # The libraries are instrumented too, and UBSan stops at its first report
  # there as well: a report that recovers is no crash to libFuzzer.
  fuzz_lib_args = ['-fsanitize=fuzzer-no-link,address,undefined', '-fno-sanitize-recover=undefined']
  fuzz_args = ['-fsanitize=fuzzer,address,undefined', '-fno-sanitize-recover=undefined']
  fuzz_opts = ['b_lundef=false']
  fuzz_codec = static_library('balancecodec_fuzz', codec_sources,
    include_directories : top_inc, dependencies : [eigen_dep, lz4_dep],
    cpp_args : fuzz_lib_args, override_options : fuzz_opts)
  fuzz_control = static_library('balancecontrol_fuzz', error_model_sources + frame_request_sources,
    include_directories : top_inc, dependencies : [eigen_dep],
    cpp_args : fuzz_lib_args, override_options : fuzz_opts)
  # GDCM itself is Debian's uninstrumented build: only our side of the DICOM
  # reader gives coverage.
  fuzz_volio = static_library('balancevolio_fuzz', volio_parser_sources,
    include_directories : top_inc, dependencies : volio_deps,
    cpp_args : fuzz_lib_args + volio_cpp_args, override_options : fuzz_opts)

  # name: [libraries, dependencies, seed directories (read only; new inputs go
  # to the build directory's corpus/NAME)]
  corpus_src = meson.current_source_dir() / 'corpus'
  fuzz_targets = {
    'fuzz_decoder' : [fuzz_codec, [lz4_dep], [corpus_src / 'decoder']],
    'fuzz_rtp_depay' : [fuzz_codec, [lz4_dep], [corpus_src / 'rtp_depay']],
    'fuzz_frame_request' : [fuzz_control, [], [corpus_src / 'frame_request']],
    'fuzz_error_model' : [fuzz_control, [eigen_dep],
                          [meson.project_source_root() / 'control' / 'models', corpus_src / 'error_model']],
    'fuzz_nrrd' : [fuzz_volio, volio_deps, [corpus_src / 'nrrd']],
    'fuzz_nifti' : [fuzz_volio, volio_deps, [corpus_src / 'nifti']],
    'fuzz_transfer_function' : [fuzz_volio, volio_deps, [corpus_src / 'transfer_function']],
    'fuzz_camera_path' : [fuzz_volio, volio_deps, [corpus_src / 'camera_path']],
  }
  if gdcm_dep.found()
    fuzz_targets += {'fuzz_dicom' : [fuzz_volio, volio_deps, [corpus_src / 'dicom']]}
  endif
  make_corpus = executable('make_corpus', 'make_corpus.cpp', dependencies : [codec_dep])
  # Writes the committed binary seeds (rtp_depay, frame_request, nifti, dicom);
  # run by hand when their format changes: make_seeds fuzz/corpus.
  executable('make_seeds', ['make_seeds.cpp'] + frame_request_sources, include_directories : top_inc,
    dependencies : [codec_dep, zlib_dep])

  # 8 s each from the committed corpora (the campaigns' coverage): the nine
  # (eight without GDCM) take at most 72 s of CPU, about 45 s on two cores
  # (tools/run-tests.sh).
  # libFuzzer reports a finding with exit status 77, which meson counts as a
  # skipped test: -error_exitcode and -timeout_exitcode make it a failure.
  fuzz_seconds = '8'
  fuzz_exes = [make_corpus]
  foreach name, t : fuzz_targets
    exe = executable(name, name + '.cpp',
      include_directories : top_inc, dependencies : t[1], link_with : t[0],
      cpp_args : fuzz_args, link_args : fuzz_args, override_options : fuzz_opts)
    fuzz_exes += exe
    corpus = meson.current_build_dir() / 'corpus' / name
    dict = meson.current_source_dir() / name.substring(5) + '.dict'
    prepare = name == 'fuzz_decoder' ? '"$4" "$1" && ' : ''
    # A finding's input is left next to the corpus, as corpus/NAME-crash-...
    # The script's arguments: corpus, target, dictionary, make_corpus, seconds,
    # then the seed directories.
    test(name, find_program('sh'),
      args : ['-c', 'mkdir -p "$1" && ' + prepare + 'c=$1 t=$2 d=$3 s=$5 && shift 5 && "$t" -max_total_time="$s" ' +
              '-timeout=10 -rss_limit_mb=2048 -error_exitcode=1 -timeout_exitcode=1 -print_final_stats=1 ' +
              '-artifact_prefix="$c-" -dict="$d" "$c" "$@"',
              'fuzz', corpus, exe.full_path(), dict, make_corpus.full_path(), fuzz_seconds] + t[2],
      depends : [exe, make_corpus], suite : 'fuzz', timeout : 120)
  endforeach
  # What tools/run-tests.sh builds: `ninja -C build-fuzz fuzz-targets`.
  alias_target('fuzz-targets', fuzz_exes)
endif
