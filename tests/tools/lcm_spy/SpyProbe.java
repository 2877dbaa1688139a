// SpyProbe: a Java agent that reads LCM's lcm-spy window from inside the lcm-spy JVM.
//
// Loaded by the lcm-spy launcher's own JVM through JAVA_TOOL_OPTIONS=-javaagent:spy_probe.jar
// (tests/tools/lcm_spy_test.sh), so lcm.spy.Spy runs exactly as tools/lcm-spy starts it.
// Once Spy's window is up it writes OUT/ready; then it polls the channel table (the Swing
// JTable of the "LCM Spy" frame, read on the event thread) until every expected channel has
// at least MIN messages and a nonzero rate, or TIMEOUT seconds pass. It opens the viewer of
// writes the table as OUT/rows.tsv (header row = the table's column names), opens the viewer
// of the first expected channel (a double click on its row, as a user would), saves a
// screenshot of the X display as OUT/lcm-spy.png (and the table then as
// OUT/rows-after-viewer.tsv) and exits the JVM: 0 if the wait condition was met, 3 on
// timeout, 4 if the window never appeared. The test script asserts on rows.tsv.
//
// Configuration (environment):
//   SPY_PROBE_OUT       output directory (must exist)
//   SPY_PROBE_CHANNELS  comma-separated channel names to wait for
//   SPY_PROBE_MIN       messages each channel needs (default 3)
//   SPY_PROBE_TIMEOUT   seconds (default 60)

import java.awt.Component;
import java.awt.Container;
import java.awt.Dimension;
import java.awt.Frame;
import java.awt.Rectangle;
import java.awt.Robot;
import java.awt.Toolkit;
import java.awt.event.MouseEvent;
import java.awt.image.BufferedImage;
import java.io.File;
import java.io.IOException;
import java.io.PrintWriter;
import java.nio.charset.StandardCharsets;
import java.util.ArrayList;
import java.util.Arrays;
import java.util.List;
import java.util.concurrent.atomic.AtomicReference;
import javax.imageio.ImageIO;
import javax.swing.JFrame;
import javax.swing.JTable;
import javax.swing.SwingUtilities;

public final class SpyProbe {
  private SpyProbe() {}

  public static void premain(String agentArgs) {
    Thread t = new Thread(SpyProbe::probe, "spy-probe");
    t.setDaemon(true);
    t.start();
  }

  private static String env(String name, String def) {
    String v = System.getenv(name);
    return (v == null || v.isEmpty()) ? def : v;
  }

  private static void log(String msg) {
    System.err.println("spy-probe: " + msg);
    System.err.flush();
  }

  private static JTable findTable(Component c) {
    if (c instanceof JTable)
      return (JTable) c;
    if (c instanceof Container) {
      for (Component child : ((Container) c).getComponents()) {
        JTable t = findTable(child);
        if (t != null)
          return t;
      }
    }
    return null;
  }

  /** The "LCM Spy" frame's channel table, or null. Runs on the event thread. */
  private static JTable spyTable() {
    for (Frame f : Frame.getFrames()) {
      if (f.isShowing() && "LCM Spy".equals(f.getTitle())) {
        JTable t = findTable(f);
        if (t != null)
          return t;
      }
    }
    return null;
  }

  private static <T> T onEdt(java.util.function.Supplier<T> s) throws Exception {
    AtomicReference<T> r = new AtomicReference<>();
    SwingUtilities.invokeAndWait(() -> r.set(s.get()));
    return r.get();
  }

  /** Header row then one row per table row, as the table shows them. */
  private static List<String[]> readTable() throws Exception {
    return onEdt(() -> {
      List<String[]> rows = new ArrayList<>();
      JTable t = spyTable();
      if (t == null)
        return rows;
      int cols = t.getColumnCount();
      String[] header = new String[cols];
      for (int c = 0; c < cols; ++c) header[c] = t.getColumnName(c);
      rows.add(header);
      for (int r = 0; r < t.getRowCount(); ++r) {
        String[] row = new String[cols];
        for (int c = 0; c < cols; ++c) {
          Object v = t.getValueAt(r, c);
          row[c] = v == null ? "" : v.toString().trim();
        }
        rows.add(row);
      }
      return rows;
    });
  }

  private static int column(String[] header, String name) {
    for (int c = 0; c < header.length; ++c) {
      if (header[c].equals(name))
        return c;
    }
    return -1;
  }

  /** True when every channel has >= min messages and a nonzero Hz. */
  private static boolean complete(List<String[]> rows, List<String> channels, long min) {
    if (rows.isEmpty())
      return false;
    String[] h = rows.get(0);
    int ch = column(h, "Channel");
    int n = column(h, "Num Msgs");
    int hz = column(h, "Hz");
    if (ch < 0 || n < 0 || hz < 0)
      return false;
    for (String want : channels) {
      boolean ok = false;
      for (String[] r : rows.subList(1, rows.size())) {
        if (!r[ch].equals(want))
          continue;
        try {
          ok = Long.parseLong(r[n]) >= min && Double.parseDouble(r[hz]) > 0.0;
        } catch (NumberFormatException e) {
          ok = false;
        }
      }
      if (!ok)
        return false;
    }
    return true;
  }

  /** Double-clicks the row of `channel` (opens Spy's viewer) and moves the viewer aside. */
  private static void openViewer(String channel) throws Exception {
    Boolean clicked = onEdt(() -> {
      JTable t = spyTable();
      if (t == null)
        return false;
      for (int r = 0; r < t.getRowCount(); ++r) {
        if (!channel.equals(String.valueOf(t.getValueAt(r, 0)).trim()))
          continue;
        Rectangle cell = t.getCellRect(r, 0, true);
        t.dispatchEvent(new MouseEvent(t, MouseEvent.MOUSE_CLICKED, System.currentTimeMillis(), 0,
            cell.x + 5, cell.y + cell.height / 2, 2, false, MouseEvent.BUTTON1));
        return true;
      }
      return false;
    });
    if (!clicked) {
      log("no row for " + channel + ": no viewer opened");
      return;
    }
    Thread.sleep(500);
    SwingUtilities.invokeAndWait(() -> {
      Frame main = null;
      for (Frame f : Frame.getFrames()) {
        if ("LCM Spy".equals(f.getTitle()))
          main = f;
      }
      for (Frame f : Frame.getFrames()) {
        if (f != main && f.isShowing() && f instanceof JFrame && main != null) {
          f.setLocation(main.getX() + main.getWidth() + 10, 0);
        }
      }
    });
  }

  private static void screenshot(File png) {
    try {
      Dimension d = Toolkit.getDefaultToolkit().getScreenSize();
      BufferedImage img = new Robot().createScreenCapture(new Rectangle(d));
      ImageIO.write(img, "png", png);
      log("screenshot " + png + " (" + d.width + "x" + d.height + ")");
    } catch (Exception e) {
      log("screenshot failed: " + e);
    }
  }

  private static void writeRows(List<String[]> rows, File tsv) throws IOException {
    try (PrintWriter w = new PrintWriter(tsv, StandardCharsets.UTF_8)) {
      for (String[] r : rows) w.println(String.join("\t", r));
    }
  }

  private static void probe() {
    int status = 4;
    try {
      File out = new File(env("SPY_PROBE_OUT", "."));
      List<String> channels = new ArrayList<>();
      for (String c : env("SPY_PROBE_CHANNELS", "").split(",")) {
        if (!c.isEmpty())
          channels.add(c);
      }
      long min = Long.parseLong(env("SPY_PROBE_MIN", "3"));
      long deadline =
          System.nanoTime() + (long) (Double.parseDouble(env("SPY_PROBE_TIMEOUT", "60")) * 1e9);
      log("waiting for the LCM Spy window; channels " + channels + ", at least " + min
          + " messages each");

      while (onEdt(SpyProbe::spyTable) == null) {
        if (System.nanoTime() > deadline) {
          log("the LCM Spy window with its channel table never appeared");
          Runtime.getRuntime().halt(4);
        }
        Thread.sleep(100);
      }
      new File(out, "ready").createNewFile();
      log("LCM Spy window up");

      List<String[]> rows = readTable();
      boolean done = false;
      while (!(done = complete(rows, channels, min)) && System.nanoTime() < deadline) {
        Thread.sleep(250);
        rows = readTable();
      }
      status = done ? 0 : 3;
      if (!done)
        log("timed out before every channel had " + min + " messages");
      // The table as it was before a viewer opened: LCM 1.3.1's Spy counts a
      // NullPointerException of a viewer that has just opened (ObjectPanel.setObject before its
      // first paint) as an "Undecodable" message of that channel.
      writeRows(rows, new File(out, "rows.tsv"));
      for (String[] r : rows) log("row: " + Arrays.toString(r));
      if (!channels.isEmpty()) {
        openViewer(channels.get(0));
        Thread.sleep(1500); // the viewer fills in from the next messages
      }
      screenshot(new File(out, "lcm-spy.png"));
      writeRows(readTable(), new File(out, "rows-after-viewer.tsv"));
    } catch (Throwable e) {
      log("failed: " + e);
      e.printStackTrace();
      status = 5;
    }
    System.out.flush();
    Runtime.getRuntime().halt(status);
  }
}
