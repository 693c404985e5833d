# Debian's OpenImageIO config lists /usr/include/opencv4 as an include directory even when OpenCV is
# not installed, and CMake rejects a missing imported include path. Drop the entries that do not
# exist. Used by the build and by the installed package config.
foreach(_oiio_target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${_oiio_target})
    foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
      get_target_property(_dirs ${_oiio_target} ${_prop})
      if(_dirs)
        set(_kept "")
        foreach(_dir IN LISTS _dirs)
          if(EXISTS "${_dir}" OR _dir MATCHES "^\\$<")
            list(APPEND _kept "${_dir}")
          endif()
        endforeach()
        set_target_properties(${_oiio_target} PROPERTIES ${_prop} "${_kept}")
      endif()
    endforeach()
  endif()
endforeach()
