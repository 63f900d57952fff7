mcap-ros2-support:
  debian:
    pip:
      packages: [mcap-ros2-support]
  fedora:
    pip:
      packages: [mcap-ros2-support]
  gentoo:
    pip:
      packages: [mcap-ros2-support]
  nixos:
    pip:
      packages: [mcap-ros2-support]
  osx:
    pip:
      packages: [mcap-ros2-support]
  ubuntu:
    pip:
      packages: [mcap-ros2-support]
python3-distutils:
  debian:
    '*': null
    bookworm: [python3-distutils]
    bullseye: [python3-distutils]
    buster: [python3-distutils]
    stretch: null
  fedora: [python3]
  gentoo: [dev-lang/python]
  nixos: [python3]
  ubuntu:
    '*': null
    bionic: [python3-distutils]
    focal: [python3-distutils]
    jammy: [python3-distutils]
python3-matplotlib:
  alpine: [py3-matplotlib]
  arch: [python-matplotlib]
  debian: [python3-matplotlib]
  fedora: [python3-matplotlib]
  freebsd: [math/py-matplotlib]
  gentoo: [dev-python/matplotlib]
  nixos: [python3Packages.matplotlib]
  openembedded: [python3-matplotlib@meta-python]
  opensuse: [python3-matplotlib]
  osx:
    pip:
      depends: [pkg-config, freetype, libpng12-dev]
      packages: [matplotlib]
  rhel:
    '*': ['python%{python3_pkgversion}-matplotlib']
    '7': null
  slackware: [python3-matplotlib]
  ubuntu: [python3-matplotlib]
python3-mujoco-pip:
  debian:
    pip:
      packages: [mujoco]
  ubuntu:
    pip:
      packages: [mujoco]
python3-numpy:
  alpine: [py3-numpy]
  arch: [python-numpy]
  debian: [python3-numpy]
  fedora: [python3-numpy]
  freebsd: [math/py-numpy]
  gentoo: [dev-python/numpy]
  nixos: [python3Packages.numpy]
  openembedded: [python3-numpy@openembedded-core]
  opensuse: [python3-numpy]
  rhel: ['python%{python3_pkgversion}-numpy']
  ubuntu: [python3-numpy]
python3-open3d:
  debian:
    '*': [python3-open3d]
    buster: null
    stretch: null
  ubuntu:
    '*': [python3-open3d]
    bionic: null
    focal: null
    noble: null
python3-pil:
  alpine: [py3-pillow]
  arch: [python-pillow]
  debian: [python3-pil]
  fedora: [python3-pillow, python3-pillow-qt]
  freebsd: [graphics/py-pillow]
  gentoo: [dev-python/pillow]
  nixos: [python3Packages.pillow]
  openembedded: [python3-pillow@meta-python]
  opensuse: [python3-Pillow]
  osx:
    pip:
      packages: [Pillow]
  rhel: [python3-pillow]
  slackware:
    slackpkg:
      packages: [python3-pillow]
  ubuntu: [python3-pil]
python3-pytest:
  alpine: [py3-pytest]
  arch: [python-pytest]
  debian: [python3-pytest]
  fedora: [python3-pytest]
  freebsd: [devel/py-pytest]
  gentoo: [dev-python/pytest]
  nixos: [python3Packages.pytest]
  openembedded: [python3-pytest@openembedded-core]
  opensuse: [python3-pytest]
  osx:
    pip:
      packages: [pytest]
  rhel: ['python%{python3_pkgversion}-pytest']
  ubuntu: [python3-pytest]
python3-rosbags-pip:
  debian:
    pip:
      packages: [rosbags]
  osx:
    pip:
      packages: [rosbags]
  ubuntu:
    pip:
      packages: [rosbags]
python3-scipy:
  arch: [python-scipy]
  debian: [python3-scipy]
  fedora: [python3-scipy]
  freebsd: [py37-scipy]
  gentoo: [sci-libs/scipy]
  macports: [py37-scipy]
  nixos: [python3Packages.scipy]
  openembedded: [python3-scipy@meta-scipy]
  opensuse: [python3-scipy]
  osx:
    pip:
      depends: [gfortran]
      packages: [scipy]
  rhel: ['python%{python3_pkgversion}-scipy']
  ubuntu: [python3-scipy]
python3-tqdm:
  alpine: [py3-tqdm]
  debian: [python3-tqdm]
  fedora: [python3-tqdm]
  nixos: [python3Packages.tqdm]
  openembedded: [python3-tqdm@meta-python]
  osx:
    pip:
      packages: [tqdm]
  rhel: [python3-tqdm]
  ubuntu:
    '*': [python3-tqdm]
python3-yaml:
  alpine: [py3-yaml]
  arch: [python-yaml]
  debian: [python3-yaml]
  fedora: [python3-PyYAML]
  freebsd: [devel/py-pyyaml]
  gentoo: [dev-python/pyyaml]
  nixos: [python3Packages.pyyaml]
  openembedded: [python3-pyyaml@openembedded-core]
  opensuse: [python3-PyYAML]
  osx:
    pip:
      packages: [pyyaml]
  rhel: ['python%{python3_pkgversion}-yaml']
  ubuntu: [python3-yaml]
