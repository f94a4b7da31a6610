// Writes tests/golden/improved_noise3.csv: points and Perlin's reference
// values, computed by ImprovedNoise.java (the independent oracle).
//
// Columns:
//   x,y,z            the f64 input point (Double.toString round-trips exactly)
//   reference        ImprovedNoise.noise(x, y, z), the untouched 2002 reference
//   wrapped          ImprovedNoise.wrappedNoise(x, y, z): the reference with the
//                    lattice index wrapped mod 256 for every finite input;
//                    equals `reference` wherever |floor| < 2^31
//   x32,y32,z32      the same point rounded to f32
//   wrapped32        wrappedNoise at the f32-rounded point, computed in f64
//
// Run from the repository root:  bash tests/golden/regenerate.sh
import java.util.Locale;
import java.util.Random;

public final class GenerateGolden {
   static StringBuilder out = new StringBuilder();
   static int rows = 0;

   static void row(double x, double y, double z) {
      double x32 = (double)(float)x, y32 = (double)(float)y, z32 = (double)(float)z;
      out.append(x).append(',').append(y).append(',').append(z).append(',')
         .append(ImprovedNoise.noise(x, y, z)).append(',')
         .append(ImprovedNoise.wrappedNoise(x, y, z)).append(',')
         .append(x32).append(',').append(y32).append(',').append(z32).append(',')
         .append(ImprovedNoise.wrappedNoise(x32, y32, z32)).append('\n');
      rows++;
   }

   public static void main(String[] args) {
      Locale.setDefault(Locale.ROOT);
      Random rng = new Random(20021);
      out.append("x,y,z,reference,wrapped,x32,y32,z32,wrapped32\n");

      // The anchor value: noise(3.14, 42, 7) = 0.13691995878400012.
      row(3.14, 42, 7);

      // Uniform random points in [-256, 256)^3 (covers the whole table twice).
      for (int i = 0; i < 1200; i++)
         row(rng.nextDouble() * 512 - 256, rng.nextDouble() * 512 - 256, rng.nextDouble() * 512 - 256);

      // Small random points in [-4, 4)^3, where most textures sample.
      for (int i = 0; i < 400; i++)
         row(rng.nextDouble() * 8 - 4, rng.nextDouble() * 8 - 4, rng.nextDouble() * 8 - 4);

      // Exact lattice points (the reference gives 0 there).
      for (int i = 0; i < 150; i++)
         row(rng.nextInt(1024) - 512, rng.nextInt(1024) - 512, rng.nextInt(1024) - 512);

      // Points within +-1e-9 and +-1e-6 of integers, on every axis.
      double[] offsets = { 1e-9, -1e-9, 1e-6, -1e-6 };
      for (double off : offsets)
         for (int i = 0; i < 100; i++)
            row(rng.nextInt(600) - 300 + off, rng.nextInt(600) - 300 + off * (i % 2 == 0 ? 1 : -1),
                rng.nextInt(600) - 300 + rng.nextDouble() * off);

      // Halves: cell centres and face centres.
      for (int i = 0; i < 150; i++)
         row(rng.nextInt(200) - 100 + 0.5, rng.nextInt(200) - 100 + (i % 2 == 0 ? 0.5 : 0.0),
             rng.nextInt(200) - 100 + 0.5);

      // Negative octant only.
      for (int i = 0; i < 200; i++)
         row(-rng.nextDouble() * 1000, -rng.nextDouble() * 1000, -rng.nextDouble() * 1000);

      // Large coordinates, 1e3 ... 1e12, both signs, with fractional parts.
      // Past 2^31 the reference's (int) cast saturates; `wrapped` is texl's.
      for (int e = 3; e <= 12; e++)
         for (int i = 0; i < 40; i++) {
            double s = Math.pow(10, e);
            row((rng.nextDouble() * 2 - 1) * s, (rng.nextDouble() * 2 - 1) * s,
                (rng.nextDouble() * 2 - 1) * s + rng.nextDouble());
         }

      System.out.print(out);
      System.err.println("rows: " + rows);
   }
}
