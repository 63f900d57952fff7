libosmesa6-dev:
  arch: [mesa]
  debian: [libosmesa6-dev]
  fedora: [mesa-libOSMesa-devel]
  gentoo: ['media-libs/mesa[osmesa]']
  ubuntu: [libosmesa6-dev]
