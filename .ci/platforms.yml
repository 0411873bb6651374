# NOT RUN. A recipe, in GitHub Actions' syntax, for what this machine cannot build or test: the
# package's wheels and the add-on's modules on Windows and macOS (docs/install.md, "Other platforms").
# The same CMake as on Linux, through scikit-build-core (pyproject.toml): one job per platform and
# Python. Nothing here has been run; .ci/run is what CI runs.
name: platforms
on: workflow_dispatch
jobs:
  wheel:
    strategy:
      fail-fast: false
      matrix:
        os: [windows-2022, macos-14, macos-13]      # windows-x64, macos-arm64, macos-x64
        python: ["3.11", "3.13", "3.14"]            # official Blender 4.2-5.0, 5.1+, the newest CPython
    runs-on: ${{ matrix.os }}
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with: { python-version: "${{ matrix.python }}" }
      - name: Eigen 3.4
        shell: bash
        run: |
          if [ "$RUNNER_OS" = Windows ]; then vcpkg install eigen3:x64-windows
            echo "CMAKE_ARGS=-DCMAKE_TOOLCHAIN_FILE=$VCPKG_INSTALLATION_ROOT/scripts/buildsystems/vcpkg.cmake" >> "$GITHUB_ENV"
          else brew install eigen; fi
      - name: Build the wheel (MSVC on Windows, Apple clang on macOS)
        run: python -m pip wheel . --no-deps -w wheelhouse
      - name: Repair (delocate on macOS, delvewheel on Windows)
        shell: bash
        run: |
          if [ "$RUNNER_OS" = macOS ]; then pip install delocate && delocate-wheel -w repaired wheelhouse/*.whl
          else pip install delvewheel && delvewheel repair -w repaired wheelhouse/*.whl; fi
      - name: The package's tests against the installed wheel
        shell: bash
        run: |
          pip install repaired/*.whl pytest scipy hypothesis
          cd "$RUNNER_TEMP" && ROTBLEND_PYTHON_DIR=none python -m pytest -q "$GITHUB_WORKSPACE/tests/python" \
            --ignore "$GITHUB_WORKSPACE/tests/python/test_addon_core.py"
      - uses: actions/upload-artifact@v4
        with: { name: "wheel-${{ matrix.os }}-${{ matrix.python }}", path: repaired/*.whl }
  blender:
    # official Blender as PyPI's bpy on each platform: the suite's Blender tests and the extension
    # install, as scripts/official.sh runs them on Linux (bpy 4.2-5.0 on 3.11, 5.1+ on 3.13)
    needs: wheel
    strategy:
      fail-fast: false
      matrix:
        os: [windows-2022, macos-14]
        bpy: ["4.2.23", "4.5.18", "5.3.1"]
    runs-on: ${{ matrix.os }}
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with: { python-version: "${{ startsWith(matrix.bpy, '5.3') && '3.13' || '3.11' }}" }
      - run: pip install "bpy==${{ matrix.bpy }}" pytest scipy hypothesis
      # then: the extension zip with the wheels of the job above in wheels/ (cmake/StageAddon.cmake's
      # layout, platforms = ["windows-x64", "macos-arm64", ...] in the manifest), and
      # tests/blender/run_pytest.py and tests/official/install_and_bake.py as on Linux
