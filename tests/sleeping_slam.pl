#!/usr/bin/perl
# A stand-in for a SLAM example that sleeps to the frame stamps, as ORB-SLAM2's do: reads the
# frame list ($ARGV[0], "stamp file ..." lines), sleeps from one stamp to the next, and writes
# one pose per frame to $ARGV[1] (TUM format; a pose depends on the frame's place in the list
# only). Perl, not sh: perl-base is in every Debian, and one process sleeps without forking.
use strict;
use warnings;
my ($list, $output) = @ARGV;
open(my $in, '<', $list) or die "$list: $!\n";
open(my $out, '>', $output) or die "$output: $!\n";
my ($n, $previous) = (0, undef);
while (my $line = <$in>) {
  next if $line =~ /^#/ || $line !~ /\S/;
  my ($stamp) = split ' ', $line;
  select(undef, undef, undef, $stamp - $previous) if defined $previous;
  $previous = $stamp;
  printf $out "%s %.6f 0 0 0 0 0 1\n", $stamp, 0.01 * $n++;
}
close($out) or die "$output: $!\n";
