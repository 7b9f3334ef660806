<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>org.fringestudio.FringeStudio</id>
  <metadata_license>CC0-1.0</metadata_license>
  <name>Fringe Studio</name>
  <summary>Structured-light 3D scanning with phase-shifted fringes</summary>
  <description>
    <p>
      Fringe Studio drives a camera and a projector to scan objects in 3D. It calibrates the
      camera and the projector with click-through wizards, projects fringe patterns full screen
      on a second display, shows phase, modulation and quality maps live and the resulting mesh
      in a 3D view, and exports PLY and OBJ.
    </p>
    <p>
      It works with GenICam cameras (GigE Vision, USB3 Vision) through Aravis and with UVC
      webcams, and it has a virtual scanner built in, so everything can be tried without hardware.
      The fringe command line tool does the same work in batch.
    </p>
  </description>
  <launchable type="desktop-id">org.fringestudio.FringeStudio.desktop</launchable>
  <categories>
    <category>Graphics</category>
    <category>Science</category>
  </categories>
  <provides>
    <binary>fringe-studio</binary>
    <binary>fringe</binary>
  </provides>
  <url type="homepage">https://example.org/fringe-studio</url>
  <developer_name>Fringe Studio developers</developer_name>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-15">
      <description>
        <p>First release: calibration wizards, phase-shifting scans, real cameras through Aravis and V4L2.</p>
      </description>
    </release>
  </releases>
</component>
